find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)

# What the viewer and the renderer show, its state, inputs and scripted
# input (no window: unit-tested without a display).
add_library(ginga_view view/dance_view.cc view/song_player.cc view/view_state.cc view/inputs.cc view/input_script.cc)
target_include_directories(ginga_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ginga_view PUBLIC tga retarget sim ginga_app mujoco::mujoco PRIVATE PkgConfig::CAIRO PkgConfig::PORTAUDIO yaml-cpp nlohmann_json::nlohmann_json)

# The window (GLFW platform adapter), the panels (Dear ImGui), the viewer
# and the offscreen screenshot and render.
add_library(ginga_viewer view/window.cc view/panels.cc view/viewer.cc view/offscreen.cc)
target_link_libraries(ginga_viewer PUBLIC ginga_view PRIVATE glfw OpenGL::GL PkgConfig::IMGUI)

# The application layer: the decisions the commands share (jobs and their runs, which robot, what kind of
# input, a dance run).
add_library(ginga_app app/robot_choice.cc app/input_kind.cc app/dance.cc app/job.cc app/job_run.cc)
target_include_directories(ginga_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ginga_app PUBLIC tga retarget sim mujoco::mujoco PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

add_executable(ginga ginga.cc commands_dance.cc commands_motion.cc commands_tga.cc commands_synth.cc commands_retarget.cc commands_check.cc commands_sweep.cc commands_export.cc commands_view.cc commands_demo.cc commands_bench.cc commands_robot.cc)
target_link_libraries(ginga PRIVATE tga retarget sim ginga_app ginga_viewer mujoco::mujoco CLI11::CLI11)
target_compile_definitions(ginga PRIVATE GINGA_VERSION="${PROJECT_VERSION}" GINGA_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
