# A sweep split in shards (ginga sweep --shard K/N) and merged (ginga sweep
# merge) gives the one-machine sweep's folder: the same summary tables and
# the same reports, byte for byte (they hold no timings); shards that do not
# add up to one list are an input error (exit 2).
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

include(${CMAKE_CURRENT_LIST_DIR}/cli_common.cmake)

function(same a b)
  file(READ "${a}" x)
  file(READ "${b}" y)
  if(NOT x STREQUAL y)
    message(FATAL_ERROR "${a} and ${b} differ:\n${x}\n----\n${y}")
  endif()
endfunction()

# Four short jobs, two of them the documented failing case (3 s of it fail
# at resolution 4 only): jobs 0 and 2 on shard 1/2, jobs 1 and 3 on shard 2/2.
set(JOBS "${SRC}/scenes/samba_mini.yaml" "${SRC}/scenes/bad_unbalanced_mini.yaml" --seconds 3 --resolution 2 4)
set(NAMES samba_mini.r2 samba_mini.r4 bad_unbalanced_mini.r2 bad_unbalanced_mini.r4)
run(1 -q sweep ${JOBS} --threads 1 -o "${WORK}/one")
expect("4 jobs: 3 pass, 1 fail" "${OUT}")
run(0 -q sweep ${JOBS} --shard 1/2 -o "${WORK}/s1")
expect("2 jobs (shard 1/2): 2 pass, 0 fail" "${OUT}")
expect("samba_mini.r2 " "${OUT}")
expect("bad_unbalanced_mini.r2 " "${OUT}")
if(EXISTS "${WORK}/s1/samba_mini.r4.check.json")
  message(FATAL_ERROR "shard 1/2 ran job 1 (samba_mini.r4), shard 2/2's")
endif()
run(1 -q sweep ${JOBS} --shard 2/2 -o "${WORK}/s2")
expect("2 jobs (shard 2/2): 1 pass, 1 fail" "${OUT}")
# The shards in any order; exit 1: a job failed.
run(1 -q sweep merge "${WORK}/s2" "${WORK}/s1" -o "${WORK}/merged")
expect("4 jobs: 3 pass, 1 fail" "${OUT}")
foreach(f summary.md summary.csv)
  same("${WORK}/one/${f}" "${WORK}/merged/${f}")
endforeach()
foreach(n ${NAMES})
  same("${WORK}/one/${n}.check.json" "${WORK}/merged/${n}.check.json")
endforeach()
# summary.json too, but for the wall times.
foreach(d one merged)
  file(READ "${WORK}/${d}/summary.json" json)
  string(REGEX REPLACE "\"wall_s\": [0-9.e+-]+" "" json_${d} "${json}")
endforeach()
if(NOT json_one STREQUAL json_merged)
  message(FATAL_ERROR "the merged summary.json is not the one-machine one:\n${json_merged}\n----\n${json_one}")
endif()
# The merged folder is a whole sweep: it merges again (as shard 1/1) to itself.
run(1 -q sweep merge "${WORK}/merged" -o "${WORK}/again")
same("${WORK}/merged/summary.md" "${WORK}/again/summary.md")

# Shards that are not one list's: exit 2, naming the problem.
run(2 -q sweep merge "${WORK}/s1" -o "${WORK}/bad")
expect("job 1 missing: no summary of shard 2/2" "${ERR}")
run(2 -q sweep merge "${WORK}/s1" "${WORK}/s1" -o "${WORK}/bad")
expect("shard 1/2 given twice" "${ERR}")
# Shard 2/2 of another list (another job file content gives another digest).
file(MAKE_DIRECTORY "${WORK}/other")
file(READ "${WORK}/s2/summary.json" part)
string(REGEX REPLACE "\"jobs_sha256\": \"[0-9a-f]+\"" "\"jobs_sha256\": \"0123\"" part "${part}")
file(WRITE "${WORK}/other/summary.json" "${part}")
run(2 -q sweep merge "${WORK}/s1" "${WORK}/other" -o "${WORK}/bad")
expect("a shard of another job list" "${ERR}")
# Shard 2/2 of the same job files run on another robot file (a copy of the
# tree with one comment added to the robot): the merge names the job and the file.
file(COPY "${SRC}/models/ginga_mini" DESTINATION "${WORK}/alt/models")
foreach(f samba_mini.yaml bad_unbalanced_mini.yaml ginga_mini_floor.xml)
  file(COPY "${SRC}/scenes/${f}" DESTINATION "${WORK}/alt/scenes")
endforeach()
file(APPEND "${WORK}/alt/models/ginga_mini/ginga_mini.xml" "<!-- another robot file -->\n")
run(1 -q sweep "${WORK}/alt/scenes/samba_mini.yaml" "${WORK}/alt/scenes/bad_unbalanced_mini.yaml" --seconds 3
    --resolution 2 4 --shard 2/2 -o "${WORK}/alt_s2")
run(2 -q sweep merge "${WORK}/s1" "${WORK}/alt_s2" -o "${WORK}/bad")
expect("alt_s2/summary.json" "${ERR}")
expect("job 0 (samba_mini.r2): its robot ../models/ginga_mini/ginga_mini.xml is not the file" "${ERR}")
# A shard's summary edited to turn its FAIL into a pass: its report says otherwise.
file(MAKE_DIRECTORY "${WORK}/edited")
file(GLOB s2_files "${WORK}/s2/*")
file(COPY ${s2_files} DESTINATION "${WORK}/edited")
file(READ "${WORK}/s2/summary.json" part)
string(REPLACE "\"FAIL\"" "\"pass\"" part "${part}")
file(WRITE "${WORK}/edited/summary.json" "${part}")
run(2 -q sweep merge "${WORK}/s1" "${WORK}/edited" -o "${WORK}/bad")
expect("its report says FAIL: not merged" "${ERR}")
file(WRITE "${WORK}/other/summary.json" "{\"format\": \"ginga-sweep-summary\", \"version\": 1}")
run(2 -q sweep merge "${WORK}/other" -o "${WORK}/bad")
expect("other/summary.json" "${ERR}")
run(2 -q sweep ${JOBS} --shard 3/2 -o "${WORK}/bad")
expect("--shard" "${ERR}")
run(2 -q sweep ${JOBS} --shard 0/2 -o "${WORK}/bad")
run(2 -q sweep -o "${WORK}/bad")
expect("JOBS is required" "${ERR}")
run(2 -q sweep ${JOBS})
run(2 -q sweep merge -o "${WORK}/bad")
run(2 -q sweep ${JOBS} --shard 1/2x -o "${WORK}/bad")
if(EXISTS "${WORK}/bad")
  message(FATAL_ERROR "a refused merge or shard wrote ${WORK}/bad")
endif()

# All jobs pass: the merge exits 0.
run(0 -q sweep "${SRC}/scenes/samba_mini.yaml" --seconds 3 --resolution 2 --shard 1/1 -o "${WORK}/pass")
run(0 -q sweep merge "${WORK}/pass" -o "${WORK}/pass_merged")
expect("1 jobs: 1 pass, 0 fail" "${OUT}")
