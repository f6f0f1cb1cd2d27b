# Built only with -DGINGA_FUZZ=ON and clang (see the README).
add_executable(fuzz_bvh fuzz_bvh.cc)
target_link_libraries(fuzz_bvh PRIVATE tga)
target_link_options(fuzz_bvh PRIVATE -fsanitize=fuzzer)
