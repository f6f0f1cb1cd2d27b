# The output policy on the command line (issue 15): every command that writes
# a file refuses an existing one (exit 2, naming it, the file left
# byte-identical and nothing else written) unless --overwrite, which
# replaces it; temporaries a killed run left beside an output are removed and
# reported by the next run.
include(${CMAKE_CURRENT_LIST_DIR}/cli_common.cmake)

set(SENTINEL "an earlier output, not to be lost\n")

# `target` holds the sentinel; ginga ARGN must refuse it (exit 2 naming it,
# the file unchanged, none of the files in `untouched` created), then with
# --overwrite exit `code` and replace it.
function(policy target code untouched)
  file(WRITE "${target}" "${SENTINEL}")
  foreach(f ${untouched})
    file(REMOVE "${f}")
  endforeach()
  run(2 ${ARGN})
  get_filename_component(name "${target}" NAME)
  expect("${name}: exists: give --overwrite to replace it" "${ERR}")
  file(READ "${target}" kept)
  if(NOT kept STREQUAL SENTINEL)
    message(FATAL_ERROR "ginga ${ARGN}: the refused output ${target} was changed")
  endif()
  foreach(f ${untouched})
    if(EXISTS "${f}")
      message(FATAL_ERROR "ginga ${ARGN}: refused, but wrote ${f}")
    endif()
  endforeach()
  run(${code} ${ARGN} --overwrite)
  file(READ "${target}" now)
  if(now STREQUAL SENTINEL)
    message(FATAL_ERROR "ginga ${ARGN} --overwrite: ${target} was not replaced")
  endif()
endfunction()

set(W "${WORK}")
set(MINI "${SRC}/models/ginga_mini/ginga_mini.xml")
set(SCENE "${SRC}/scenes/ginga_mini_floor.xml")
run(0 reference samba --seconds 8 -o "${W}/s.bvh" --beats "${W}/s.txt")

policy("${W}/ref.bvh" 0 "${W}/ref.txt" reference samba --seconds 2 -o "${W}/ref.bvh" --beats "${W}/ref.txt")
policy("${W}/ref.txt" 0 "${W}/ref.bvh" reference samba --seconds 2 -o "${W}/ref.bvh" --beats "${W}/ref.txt")
policy("${W}/c.csv" 0 "" convert "${W}/s.bvh" "${W}/c.csv")
policy("${W}/map.yaml" 0 "" info "${W}/s.bvh" --propose-map -o "${W}/map.yaml")
policy("${W}/b.txt" 0 "" beats "${W}/s.bvh" --beats-per-bar 2 -o "${W}/b.txt")
policy("${W}/m.yaml" 0 "" analyze "${W}/s.bvh" --beats "${W}/s.txt" --beats-per-bar 2 -o "${W}/m.yaml")
# --beats-out: refused before the model is written.
policy("${W}/used.txt" 0 "${W}/m2.yaml" analyze "${W}/s.bvh" --estimate-beats --beats-per-bar 2 -o "${W}/m2.yaml" --beats-out "${W}/used.txt")
policy("${W}/syn.csv" 0 "" synth "${W}/m.yaml" --seconds 2 -o "${W}/syn.csv")
# retarget writes the trajectory and its CSV: either existing is refused, neither is written then.
policy("${W}/t.json" 0 "${W}/t.csv" retarget "${W}/m.yaml" --robot "${MINI}" --seconds 2 -o "${W}/t.json")
policy("${W}/t.csv" 0 "${W}/t.json" retarget "${W}/m.yaml" --robot "${MINI}" --seconds 2 -o "${W}/t.json")
policy("${W}/t.check.json" 0 "" check "${W}/t.json" --robot "${SCENE}" --kinematic-only --report "${W}/t.check.json")
# The experiment's table and figures in an existing folder: refused before any synthesis.
file(MAKE_DIRECTORY "${W}/exp")
file(WRITE "${W}/exp/table2.md" "${SENTINEL}")
run(2 experiment "${W}/s.bvh" --beats "${W}/s.txt" --beats-per-bar 2 --runs 1 -o "${W}/exp")
expect("table2.md: exists: give --overwrite" "${ERR}")

# Temporaries a killed run left (OUTPUT.ginga-tmp.XXXXXX, also with a suffix as
# ffmpeg's) are removed and named; a file that merely looks alike is kept.
file(WRITE "${W}/c.csv.ginga-tmp.Ab12Cd" "half a file")
file(WRITE "${W}/c.csv.ginga-tmp.Zz99Yy.mp4" "half a video")
file(WRITE "${W}/c.csv.ginga-tmp.notours" "someone else's")
run(0 convert "${W}/s.bvh" "${W}/c.csv" --overwrite)
expect("removed ${W}/c.csv.ginga-tmp.Ab12Cd: a temporary an interrupted run left behind" "${ERR}")
expect("removed ${W}/c.csv.ginga-tmp.Zz99Yy.mp4" "${ERR}")
foreach(f c.csv.ginga-tmp.Ab12Cd c.csv.ginga-tmp.Zz99Yy.mp4)
  if(EXISTS "${W}/${f}")
    message(FATAL_ERROR "the stale temporary ${f} was not removed")
  endif()
endforeach()
if(NOT EXISTS "${W}/c.csv.ginga-tmp.notours")
  message(FATAL_ERROR "a file that is no temporary of ginga's was removed")
endif()
# Found even when the run then refuses the output.
file(WRITE "${W}/c.csv.ginga-tmp.Qq11Rr" "half a file")
run(2 convert "${W}/s.bvh" "${W}/c.csv")
expect("removed ${W}/c.csv.ginga-tmp.Qq11Rr" "${ERR}")
# No temporary of ours is left in the folder after all these runs.
file(GLOB left "${W}/*.ginga-tmp.??????" "${W}/*.ginga-tmp.??????.*")
if(left)
  message(FATAL_ERROR "temporaries left behind: ${left}")
endif()
