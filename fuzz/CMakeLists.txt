# Fuzz targets. Two drivers for the same targets:
#  - with clang and -DSHAKETRAJ_FUZZ=ON (the library built with -fsanitize=fuzzer-no-link),
#    libFuzzer: ctest label `fuzz` replays each seed corpus and runs a fixed-seed bounded
#    number of coverage-guided mutations (SHAKETRAJ_FUZZ_RUNS); `cmake --build <dir>
#    --target fuzz` runs each target for SHAKETRAJ_FUZZ_SECONDS seconds, new inputs kept
#    in <build>/fuzz/corpus_<target>/;
#  - otherwise (every test build), replay_main.cpp: the corpus and a fixed-seed sequence of
#    SHAKETRAJ_FUZZ_RUNS blind mutants of it, label `fuzz`.
set(SHAKETRAJ_FUZZ_RUNS 20000 CACHE STRING "mutations per fuzz target in the test run")
set(SHAKETRAJ_FUZZ_SECONDS 300 CACHE STRING "seconds per fuzz target for the 'fuzz' target")
if(NOT SHAKETRAJ_FUZZ)
  foreach(name record config)
    add_executable(fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    target_compile_options(fuzz_${name} PRIVATE ${SHAKETRAJ_WARNINGS})
    target_link_libraries(fuzz_${name} PRIVATE shaketraj::shaketraj)
    set(scratch ${CMAKE_CURRENT_BINARY_DIR}/replay_${name})
    file(MAKE_DIRECTORY ${scratch})
    add_test(NAME fuzz_${name}
             COMMAND fuzz_${name} -seed=1 -runs=${SHAKETRAJ_FUZZ_RUNS} -max_len=4096
                     ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
             WORKING_DIRECTORY ${scratch})
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
  endforeach()
  return()
endif()
set(_fuzz_runs)
foreach(name record config)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${SHAKETRAJ_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE shaketraj::shaketraj)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  # -timeout: one input taking over 10 s is a hang; -rss_limit_mb: a header that asks for
  # 10^8 samples must not be allocated.
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${name}>
                   -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/test_corpus_${name} -DCORPUS=${corpus}
                   "-DARGS=-seed=1 -runs=${SHAKETRAJ_FUZZ_RUNS} -timeout=10 -rss_limit_mb=1024 -max_len=4096"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 600)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  list(APPEND _fuzz_runs
       COMMAND ${CMAKE_COMMAND} -E make_directory ${work}
       COMMAND $<TARGET_FILE:fuzz_${name}> -max_total_time=${SHAKETRAJ_FUZZ_SECONDS} -timeout=10
               -rss_limit_mb=1024 -max_len=4096 -print_final_stats=1 ${work} ${corpus})
endforeach()
add_custom_target(fuzz ${_fuzz_runs} DEPENDS fuzz_record fuzz_config USES_TERMINAL
                  COMMENT "fuzzing each target for ${SHAKETRAJ_FUZZ_SECONDS} s")
