find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: one file per unit, tests/test_<unit>.cpp, all in one executable.
file(GLOB SHAKETRAJ_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
# Test files (names without .cpp) to leave out; scripts/test.sh leaves the long numerical
# ones out of its sanitizer build (they run in the Release suite).
set(SHAKETRAJ_TEST_EXCLUDE "" CACHE STRING "Test files (names without .cpp) left out of shaketraj_tests")
foreach(_x ${SHAKETRAJ_TEST_EXCLUDE})
  if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${_x}.cpp")
    message(FATAL_ERROR "SHAKETRAJ_TEST_EXCLUDE: no test file tests/${_x}.cpp")
  endif()
  list(FILTER SHAKETRAJ_TEST_SOURCES EXCLUDE REGEX "/${_x}\\.cpp$")
endforeach()
add_executable(shaketraj_tests ${SHAKETRAJ_TEST_SOURCES})
target_compile_options(shaketraj_tests PRIVATE ${SHAKETRAJ_WARNINGS})
target_include_directories(shaketraj_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shaketraj_tests PRIVATE shaketraj::shaketraj shaketraj_runners GTest::gtest_main
  SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared yaml-cpp Ipopt::Ipopt NLopt::nlopt CSDP::CSDP)
target_compile_definitions(shaketraj_tests PRIVATE
  SHAKETRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHAKETRAJ_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  SHAKETRAJ_CLI="$<TARGET_FILE:shaketraj_cli>"
  SHAKETRAJ_VERSION="${PROJECT_VERSION}")
add_dependencies(shaketraj_tests shaketraj_cli)
gtest_discover_tests(shaketraj_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Every public header compiles on its own.
file(GLOB_RECURSE SHAKETRAJ_PUBLIC_HEADERS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/shaketraj/*.hpp)
set(_hdr_sources)
foreach(h ${SHAKETRAJ_PUBLIC_HEADERS})
  string(MAKE_C_IDENTIFIER ${h} id)
  set(f ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
  file(CONFIGURE OUTPUT ${f} CONTENT "#include <${h}>\n#include <${h}>\nint ${id}_dummy() { return 0; }\n")
  list(APPEND _hdr_sources ${f})
endforeach()
add_library(shaketraj_header_check OBJECT ${_hdr_sources})
target_compile_options(shaketraj_header_check PRIVATE ${SHAKETRAJ_WARNINGS})
target_link_libraries(shaketraj_header_check PRIVATE shaketraj::shaketraj)

# A consumer project built against the installed tree with find_package(shaketraj).
if(NOT SHAKETRAJ_SANITIZE)
  add_test(NAME install_and_consume
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_test -DGENERATOR=${CMAKE_GENERATOR}
                   -DDATA_FILE=${PROJECT_SOURCE_DIR}/data/table_a.yaml
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
  set_tests_properties(install_and_consume PROPERTIES LABELS integration TIMEOUT 600)
endif()

# The fixed-rate loop allocates nothing: a counting hook on the process's allocator (not
# with the sanitizers, which replace the allocator themselves).
if(NOT SHAKETRAJ_SANITIZE)
  add_executable(alloc_loop alloc/alloc_loop.cpp)
  target_compile_options(alloc_loop PRIVATE ${SHAKETRAJ_WARNINGS})
  target_link_libraries(alloc_loop PRIVATE shaketraj::shaketraj)
  add_test(NAME alloc_loop COMMAND alloc_loop ${PROJECT_SOURCE_DIR}/data/table_a.yaml)
  set_tests_properties(alloc_loop PROPERTIES LABELS unit TIMEOUT 120)
endif()

# The embedding example, run end to end: solve, drive file, fixed-rate loop, recompute.
if(SHAKETRAJ_BUILD_EXAMPLES)
  add_test(NAME example_lab_loop
           COMMAND lab_loop ${PROJECT_SOURCE_DIR}/data/table_a.yaml --record ${PROJECT_SOURCE_DIR}/data/synthetic_default.csv
                   --window 0 3 --out ${CMAKE_CURRENT_BINARY_DIR}/lab_loop_out)
  set_tests_properties(example_lab_loop PROPERTIES LABELS integration TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "tracking +max \\|x_ref - x\\| [0-9.]+ mm.*\nok")
endif()
