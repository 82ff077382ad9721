# The Python package shaketraj (docs/python.md): the extension shaketraj._core (src/) over
# the library and the runners, the package's Python files (shaketraj/) and its type stubs.
#
# The package is staged in <build>/python/shaketraj (PYTHONPATH=<build>/python imports it);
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
