# A stand-in for lab control code: embeds shaketraj through find_package.
cmake_minimum_required(VERSION 3.25)
project(shaketraj_consumer LANGUAGES C CXX)
find_package(shaketraj 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE shaketraj::shaketraj)
