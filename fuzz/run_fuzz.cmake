# Runs a fuzz target on a fresh scratch corpus seeded from the source corpus (libFuzzer
# writes new inputs into its first corpus directory; the source tree must stay as it is).
# -D FUZZER=<exe> -D SCRATCH=<dir> -D CORPUS=<dir> -D ARGS="<libFuzzer flags>"
file(REMOVE_RECURSE ${SCRATCH})
file(MAKE_DIRECTORY ${SCRATCH})
separate_arguments(args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${FUZZER} ${args} ${SCRATCH} ${CORPUS} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (${rc}); the crashing input is in the working directory (crash-*)")
endif()
