find_package(OpenSSL REQUIRED)
add_library(retarget robot.cc robot_inspect.cc ik.cc retarget.cc balance.cc trajectory_io.cc job.cc pipeline.cc hardware.cc)
target_include_directories(retarget PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(retarget PUBLIC tga mujoco::mujoco Eigen3::Eigen PRIVATE yaml-cpp OpenSSL::Crypto nlohmann_json::nlohmann_json)
