find_package(Threads REQUIRED)
# libzip by pkg-config: Debian's CMake config also wants the zip tools installed.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
add_library(sim sim.cc tracker.cc robustness.cc sweep.cc export.cc lowest_point.cc)
target_include_directories(sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim PUBLIC retarget mujoco::mujoco PRIVATE nlohmann_json::nlohmann_json Threads::Threads PkgConfig::LIBZIP)
