find_package(Catch2 REQUIRED)
include(Catch)

# Where the shared real recordings live (tests skip with a message if absent).
set(GINGA_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder with the shared mocap recordings")

# Parser and I/O tests: also run under AddressSanitizer + UBSan in CI.
add_executable(test_tga_io
  tga/test_bvh.cc tga/test_position_io.cc tga/test_skeleton_map.cc tga/test_rig_proposal.cc tga/test_shared_data.cc tga/test_limits.cc tga/test_output.cc)
# Everything else on the TGA library.
add_executable(test_tga tga/test_recording.cc tga/test_reference_dancer.cc tga/test_meter.cc
  tga/test_beat_estimation.cc tga/test_analysis.cc tga/test_spline.cc tga/test_synthesis.cc
  tga/test_evaluation.cc tga/test_experiment.cc tga/test_audio_beats.cc tga/test_glitches.cc tga/test_enum_names.cc
  tga/test_beat_source.cc)

# Choreography models (issue 17).
add_executable(test_choreography tga/test_choreography.cc tga/test_unit_index.cc)

# Retargeting (MuJoCo).
add_executable(test_retarget tga/test_choreography_retarget.cc retarget/test_robot.cc retarget/test_robot_inspect.cc retarget/test_ik.cc retarget/test_retarget.cc
  retarget/test_balance.cc retarget/test_hardware.cc retarget/test_limbs.cc retarget/test_configuration.cc retarget/test_velocity_limit.cc
  retarget/test_torque_limit.cc retarget/test_contact_wrench.cc retarget/test_steps.cc retarget/test_pelvis_turn.cc mujoco_warnings.cc)

# Simulation (MuJoCo).
add_executable(test_sim sim/test_sim.cc sim/test_reference_dances.cc sim/test_export.cc sim/test_certificate.cc
  sim/test_noslip.cc mujoco_warnings.cc)

foreach(t test_tga_io test_tga test_choreography test_retarget test_sim)
  target_link_libraries(${t} PRIVATE tga Catch2::Catch2WithMain nlohmann_json::nlohmann_json)
  target_include_directories(${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${t} PRIVATE GINGA_SHARED_DATA="${GINGA_SHARED_DATA}" GINGA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# --warn NoTests: a test name ctest cannot run (one with a ";") fails instead of running nothing.
catch_discover_tests(test_tga_io EXTRA_ARGS --warn NoTests PROPERTIES LABELS io)
target_link_libraries(test_tga PRIVATE PkgConfig::SNDFILE)
catch_discover_tests(test_tga EXTRA_ARGS --warn NoTests PROPERTIES LABELS tga)
catch_discover_tests(test_choreography EXTRA_ARGS --warn NoTests PROPERTIES LABELS tga)
target_link_libraries(test_retarget PRIVATE retarget)
catch_discover_tests(test_retarget EXTRA_ARGS --warn NoTests PROPERTIES LABELS retarget)
# The reference dances, exports and certificates run the shipped jobs (tools/app).
target_link_libraries(test_sim PRIVATE sim ginga_app PkgConfig::LIBZIP)
catch_discover_tests(test_sim EXTRA_ARGS --warn NoTests PROPERTIES LABELS sim)

# What the viewer shows, without OpenGL.
add_executable(test_view_lib tools/test_dance_view.cc tools/test_view_state.cc mujoco_warnings.cc)
target_link_libraries(test_view_lib PRIVATE ginga_view Catch2::Catch2WithMain)
target_include_directories(test_view_lib PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_view_lib PRIVATE GINGA_SHARED_DATA="${GINGA_SHARED_DATA}" GINGA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(test_view_lib EXTRA_ARGS --warn NoTests PROPERTIES LABELS tools)

# The application layer (tools/app): the decisions the commands share, job files.
add_executable(test_app tools/test_app.cc tools/test_job.cc tools/test_job_file.cc mujoco_warnings.cc)
target_link_libraries(test_app PRIVATE ginga_app Catch2::Catch2WithMain)
target_include_directories(test_app PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_app PRIVATE GINGA_SHARED_DATA="${GINGA_SHARED_DATA}" GINGA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(test_app EXTRA_ARGS --warn NoTests PROPERTIES LABELS tools)

# The command line: exit codes and messages.
add_test(NAME cli COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_cli.cmake)
set_tests_properties(cli PROPERTIES LABELS "cli")
# The output policy and hostile inputs on the command line (issue 15).
add_test(NAME cli_outputs COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_outputs -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_outputs_cli.cmake)
add_test(NAME cli_hostile COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_hostile -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_hostile_cli.cmake)
set_tests_properties(cli_outputs cli_hostile PROPERTIES LABELS "cli")
add_test(NAME cli_robot COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cli_robot -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_robot_cli.cmake)
set_tests_properties(cli_robot PROPERTIES LABELS "cli")

# ginga dance end to end (retargeting, the robust check and a render: about a minute).
add_test(NAME dance COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/dance -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_dance.cmake)
set_tests_properties(dance PROPERTIES LABELS "cli")

# The viewer: a headless screenshot (xvfb-run), checked by a small PNG reader.
add_executable(png_check tools/png_check.cc)
target_link_libraries(png_check PRIVATE PkgConfig::CAIRO)
add_test(NAME view COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DPNG_CHECK=$<TARGET_FILE:png_check> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/view
         -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_view.cmake)
set_tests_properties(view PROPERTIES LABELS "view")
# The window driven by scripted input (xvfb-run): keys, mouse, screenshots.
add_test(NAME view_script COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DPNG_CHECK=$<TARGET_FILE:png_check> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/view_script
         -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_view_script.cmake)
set_tests_properties(view_script PROPERTIES LABELS "view")

# ginga sweep --shard K/N and sweep merge: the merged shards equal a one-machine sweep.
add_test(NAME sweep_shard COMMAND ${CMAKE_COMMAND} -DGINGA=$<TARGET_FILE:ginga> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sweep_shard -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_sweep_shard.cmake)
set_tests_properties(sweep_shard PROPERTIES LABELS "cli")
# The sweep's shards and their merge on hand-built summaries.
target_sources(test_sim PRIVATE sim/test_sweep.cc)
target_sources(test_sim PRIVATE sim/test_lowest_point.cc)
