find_package(Threads REQUIRED)
add_library(sim sim.cc sweep.cc)
target_include_directories(sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sim PUBLIC retarget mujoco::mujoco PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
