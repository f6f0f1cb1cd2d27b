# ginga robot inspect / robot map: exit codes (0 ok, 1 something missing for
# TGA-20, 2 bad input) and what they print.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

# Runs ginga with ARGN; fails unless it exits `code` and stdout+stderr contain `text`.
function(ginga_expect code text)
  execute_process(COMMAND ${GINGA} ${ARGN} RESULT_VARIABLE got OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(FIND "${out}${err}" "${text}" at)
  if(NOT got EQUAL code OR at EQUAL -1)
    message(FATAL_ERROR "ginga ${ARGN}: exit ${got} (expected ${code}), looking for '${text}' in\nstdout: ${out}\nstderr: ${err}")
  endif()
endfunction()

set(MINI "${SRC}/models/ginga_mini/ginga_mini.xml")
ginga_expect(0 "inspect" robot --help)
ginga_expect(0 "collision feet: left 'l_foot' (1 geoms), right 'r_foot' (1 geoms)" robot inspect "${MINI}")
ginga_expect(0 "position servo" robot inspect "${MINI}" --map "${SRC}/models/ginga_mini/tga_map.yaml")
ginga_expect(0 "TGA-20 (proposed from the kinematic tree): all 20 landmarks placed" robot inspect "${MINI}")
ginga_expect(0 "-> ${WORK}/mini_map.yaml" robot map "${MINI}" -o "${WORK}/mini_map.yaml")
ginga_expect(2 "exists: give --overwrite" robot map "${MINI}" -o "${WORK}/mini_map.yaml")
ginga_expect(0 "20 landmarks" robot map "${MINI}" -o "${WORK}/mini_map.yaml" --overwrite)
ginga_expect(0 "all 20 landmarks placed" robot inspect "${MINI}" --map "${WORK}/mini_map.yaml")

# Third-party robots, when present: gears and Menagerie's servos read right.
set(HUMANOID "/usr/share/mujoco/model/humanoid/humanoid.xml")
if(EXISTS "${HUMANOID}")
  ginga_expect(0 "+-120 N m joint" robot inspect "${HUMANOID}")
endif()
set(G1 "${SRC}/../shared/robots/unitree_g1/g1.xml")
if(EXISTS "${G1}")
  ginga_expect(0 "left_hip_pitch_joint         position servo         1" robot inspect "${G1}" --map "${SRC}/models/unitree_g1/tga_map.yaml")
  ginga_expect(0 "collision feet: left 'left_ankle_roll_link' (4 geoms)" robot inspect "${G1}")
else()
  message(STATUS "skipped the G1: ${G1} is absent")
endif()

# A legs-only robot: described, exit 1 naming what it lacks; no map written.
file(WRITE "${WORK}/legs.xml" "<mujoco><compiler angle='radian'/><worldbody><body name='pelvis' pos='0 0 0.5'><freejoint/><geom type='box' size='.05 .1 .03'/>
<body name='l_thigh' pos='0 .06 -.03'><joint axis='0 1 0' range='-1 1' limited='true'/><geom type='capsule' fromto='0 0 0 0 0 -.2' size='.02'/>
<body name='l_shin' pos='0 0 -.2'><joint axis='0 1 0' range='0 2' limited='true'/><geom type='capsule' fromto='0 0 0 0 0 -.2' size='.02'/>
<body name='l_foot' pos='0 0 -.2'><joint axis='0 1 0' range='-1 1' limited='true'/><geom type='box' pos='.02 0 -.04' size='.06 .03 .01'/></body></body></body>
<body name='r_thigh' pos='0 -.06 -.03'><joint axis='0 1 0' range='-1 1' limited='true'/><geom type='capsule' fromto='0 0 0 0 0 -.2' size='.02'/>
<body name='r_shin' pos='0 0 -.2'><joint axis='0 1 0' range='0 2' limited='true'/><geom type='capsule' fromto='0 0 0 0 0 -.2' size='.02'/>
<body name='r_foot' pos='0 0 -.2'><joint axis='0 1 0' range='-1 1' limited='true'/><geom type='box' pos='.02 0 -.04' size='.06 .03 .01'/></body></body></body>
</body></worldbody></mujoco>")
ginga_expect(1 "11 of 20 landmarks have no body: mid_torso, neck, head, left_shoulder" robot inspect "${WORK}/legs.xml")
ginga_expect(1 "no arms:" robot inspect "${WORK}/legs.xml")
ginga_expect(2 "no complete TGA-20 map: no body found for mid_torso" robot map "${WORK}/legs.xml" -o "${WORK}/legs_map.yaml")
if(EXISTS "${WORK}/legs_map.yaml")
  message(FATAL_ERROR "robot map wrote a map it could not complete")
endif()

# Bad files: exit 2 naming the file.
file(WRITE "${WORK}/broken.xml" "<mujoco><worldbody><body><geom type='box'/></worldbody>")
ginga_expect(2 "broken.xml" robot inspect "${WORK}/broken.xml")
ginga_expect(2 "MuJoCo cannot load it" robot map "${WORK}/broken.xml" -o "${WORK}/never.yaml")
ginga_expect(2 "never_there.xml" robot inspect "${WORK}/never_there.xml")
