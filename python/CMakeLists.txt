# The Python package shaketraj (docs/python.md): the extension shaketraj._core (src/) over
# the library and the runners, the package's Python files (shaketraj/), its type stubs, and
# its pytest run (tests/, ctest label `python`).
#
# The package is staged in <build>/python/shaketraj (the ctest run imports it from there);
# `pip install .` installs the component `python` of this project into the wheel.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _nanobind_found)
if(NOT _nanobind_found EQUAL 0)
  message(FATAL_ERROR "SHAKETRAJ_PYTHON: nanobind is not installed for ${Python_EXECUTABLE} "
                      "(scripts/setup.sh --python makes build/venv with it)")
endif()
find_package(nanobind CONFIG REQUIRED)

set(SHAKETRAJ_PYTHON_STAGE ${CMAKE_CURRENT_BINARY_DIR}/shaketraj)

# NOMINSIZE: the templates the module instantiates run at the library's optimisation.
nanobind_add_module(shaketraj_python NOMINSIZE src/module.cpp src/runs.cpp)
set_target_properties(shaketraj_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${SHAKETRAJ_PYTHON_STAGE})
target_compile_options(shaketraj_python PRIVATE ${SHAKETRAJ_WARNINGS})
target_compile_definitions(shaketraj_python PRIVATE SHAKETRAJ_VERSION="${PROJECT_VERSION}")
target_link_libraries(shaketraj_python PRIVATE shaketraj_runners yaml-cpp)

# The package's Python files beside the module.
file(GLOB SHAKETRAJ_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaketraj/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/shaketraj/py.typed)
set(_staged)
foreach(f ${SHAKETRAJ_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${SHAKETRAJ_PYTHON_STAGE}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f}
                             ${SHAKETRAJ_PYTHON_STAGE}/${name} DEPENDS ${f})
  list(APPEND _staged ${SHAKETRAJ_PYTHON_STAGE}/${name})
endforeach()
add_custom_target(shaketraj_python_files ALL DEPENDS ${_staged})
add_dependencies(shaketraj_python shaketraj_python_files)

# The stubs of the extension, made by nanobind's stubgen from the built module (imported
# as a top-level module, so numpy need not be there at build time).
nanobind_add_stub(shaketraj_python_stub MODULE _core OUTPUT ${SHAKETRAJ_PYTHON_STAGE}/_core.pyi
                  PYTHON_PATH ${SHAKETRAJ_PYTHON_STAGE} DEPENDS shaketraj_python)

install(TARGETS shaketraj_python LIBRARY DESTINATION shaketraj COMPONENT python EXCLUDE_FROM_ALL)
install(FILES ${SHAKETRAJ_PYTHON_FILES} ${SHAKETRAJ_PYTHON_STAGE}/_core.pyi DESTINATION shaketraj
        COMPONENT python EXCLUDE_FROM_ALL)

# The pytest run: the staged package against the CLI built here (tests/conftest.py).
if(SHAKETRAJ_BUILD_TESTS AND SHAKETRAJ_BUILD_APPS)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pytest, numpy, pyrotd"
                  RESULT_VARIABLE _pytest_found OUTPUT_QUIET ERROR_QUIET)
  if(_pytest_found EQUAL 0)
    add_test(NAME python COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                                 ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    # COST: started first by a parallel ctest (15 s on one core), not left as the tail.
    set_tests_properties(python PROPERTIES
      LABELS python TIMEOUT 600 COST 100 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SHAKETRAJ_CLI=$<TARGET_FILE:shaketraj_cli>;MPLBACKEND=Agg")
  else()
    message(WARNING "SHAKETRAJ_PYTHON: ${Python_EXECUTABLE} lacks pytest, numpy or pyrotd: no ctest `python` "
                    "(scripts/setup.sh --python installs them)")
  endif()
endif()
