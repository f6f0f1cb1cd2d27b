cmake_minimum_required(VERSION 3.22)
project(ginga VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GINGA_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
option(GINGA_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(GINGA_TESTS "Build the tests" ON)

add_compile_options(-Wall -Wextra)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 false positive inside std::string concatenation (GCC bug 105651).
  add_compile_options(-Wno-restrict)
endif()
if(GINGA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(mujoco REQUIRED)

add_subdirectory(tga)
add_subdirectory(tools)

if(GINGA_TESTS)
  include(CTest)
  add_subdirectory(tests)
endif()
