add_executable(ginga ginga.cc commands_motion.cc commands_tga.cc commands_synth.cc commands_retarget.cc commands_check.cc commands_sweep.cc commands_export.cc commands_demo.cc commands_bench.cc)
target_link_libraries(ginga PRIVATE tga retarget sim mujoco::mujoco CLI11::CLI11)
target_compile_definitions(ginga PRIVATE GINGA_VERSION="${PROJECT_VERSION}" GINGA_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
