find_package(CLI11 REQUIRED)

# The runners: what the CLI runs beyond one library call (the batch pool, the frequency
# sweep); a static library the CLI and the tests link.
file(GLOB SHAKETRAJ_RUNNER_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/runners/*.cpp")
add_library(shaketraj_runners STATIC ${SHAKETRAJ_RUNNER_SOURCES})
target_compile_options(shaketraj_runners PRIVATE ${SHAKETRAJ_WARNINGS})
target_include_directories(shaketraj_runners PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shaketraj_runners PUBLIC shaketraj::shaketraj)
# The Python module links the runners too.
set_target_properties(shaketraj_runners PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB SHAKETRAJ_APP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/shaketraj/*.cpp")
add_executable(shaketraj_cli ${SHAKETRAJ_APP_SOURCES})
set_target_properties(shaketraj_cli PROPERTIES OUTPUT_NAME shaketraj RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_options(shaketraj_cli PRIVATE ${SHAKETRAJ_WARNINGS})
# `shaketraj --version` prints the project version of the top-level CMakeLists.txt.
target_compile_definitions(shaketraj_cli PRIVATE SHAKETRAJ_VERSION="${PROJECT_VERSION}")
target_link_libraries(shaketraj_cli PRIVATE shaketraj_runners CLI11::CLI11)
install(TARGETS shaketraj_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The command files each parse CLI11, yaml-cpp and the library's headers for a few lines of
# their own: compiled five to a translation unit (CMake's unity build) they take two fifths
# of the CPU (docs/performance.md#build-and-ci). A helper in a file's anonymous namespace must
# then not share its name with another file's.
set_target_properties(shaketraj_cli shaketraj_runners PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
