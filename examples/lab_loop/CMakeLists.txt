# The embedding example. Part of the shaketraj build (SHAKETRAJ_BUILD_EXAMPLES), or on its
# own against an installed shaketraj:
#   cmake -S examples/lab_loop -B build-example -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-example
cmake_minimum_required(VERSION 3.20)
if(NOT TARGET shaketraj::shaketraj)
  project(shaketraj_lab_loop LANGUAGES CXX)
  find_package(shaketraj REQUIRED)
endif()
add_executable(lab_loop lab_loop.cpp)
target_compile_features(lab_loop PRIVATE cxx_std_20)
target_link_libraries(lab_loop PRIVATE shaketraj::shaketraj)
