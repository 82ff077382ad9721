find_package(GTest REQUIRED)
include(GoogleTest)

# Two test executables, one file per unit in each:
#  - shaketraj_tests, tests/test_<unit>.cpp, ctest label `unit`: fast (a few seconds at most);
#  - shaketraj_slow_tests, tests/slow/test_<unit>.cpp, label `slow`: the long numerical
#    studies (the El Centro solves, the discrete PRONTO's convergence studies, the periodic
#    solves, the two-thread reproductions, the back-end cross-checks).
# `ctest -L unit` is the quick loop; scripts/test.sh runs every label in the Release build.
function(shaketraj_test_executable name label)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${SHAKETRAJ_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE shaketraj::shaketraj shaketraj_runners GTest::gtest_main
    SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared yaml-cpp Ipopt::Ipopt NLopt::nlopt CSDP::CSDP)
  target_compile_definitions(${name} PRIVATE
    SHAKETRAJ_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHAKETRAJ_CLI="$<TARGET_FILE:shaketraj_cli>"
    SHAKETRAJ_VERSION="${PROJECT_VERSION}")
  add_dependencies(${name} shaketraj_cli)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
endfunction()
if(SHAKETRAJ_TSAN)
  # ThreadSanitizer: the tests of the two threads of the online trial and their handoff
  # (scripts/sanitize.sh), nothing else.
  shaketraj_test_executable(shaketraj_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/test_online.cpp
                            ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_online.cpp)
  return()
endif()
file(GLOB SHAKETRAJ_UNIT_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
file(GLOB SHAKETRAJ_SLOW_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/slow/test_*.cpp")
shaketraj_test_executable(shaketraj_tests unit ${SHAKETRAJ_UNIT_TEST_SOURCES})
shaketraj_test_executable(shaketraj_slow_tests slow ${SHAKETRAJ_SLOW_TEST_SOURCES})
# GoogleTest and Eigen, which every test file includes, parsed once for both executables
# (the slow one then builds after the unit one).
option(SHAKETRAJ_TEST_PCH "Precompile the GoogleTest and Eigen headers of the test executables" OFF)
if(SHAKETRAJ_TEST_PCH)
  target_precompile_headers(shaketraj_tests PRIVATE <gtest/gtest.h> <Eigen/Dense> <cmath> <string> <vector>)
  target_precompile_headers(shaketraj_slow_tests REUSE_FROM shaketraj_tests)
endif()

# Source checks, no build needed: layers depend one way (tests/layers.cmake), and nothing
# refers to a document outside the repository (tests/references.cmake).
foreach(check layers references)
  add_test(NAME ${check} COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                                 -P ${CMAKE_CURRENT_SOURCE_DIR}/${check}.cmake)
  set_tests_properties(${check} PROPERTIES LABELS unit TIMEOUT 60)
endforeach()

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
  set_tests_properties(install_and_consume PROPERTIES LABELS slow TIMEOUT 600)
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
  set_tests_properties(example_lab_loop PROPERTIES LABELS slow TIMEOUT 600
                       PASS_REGULAR_EXPRESSION "tracking +max \\|x_ref - x\\| [0-9.]+ mm.*\nok")
endif()
