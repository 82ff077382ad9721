cmake_minimum_required(VERSION 3.25)
project(shaketraj VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Compatible trajectories for servo-hydraulic shaketables")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# A fresh build by `pip install .` (scikit-build-core defines SKBUILD) builds the Python
# module only; a build directory configured before keeps its choices.
if(DEFINED SKBUILD)
  set(_shaketraj_extras OFF)
else()
  set(_shaketraj_extras ON)
endif()
option(SHAKETRAJ_BUILD_TESTS "Build the GoogleTest suite" ${_shaketraj_extras})
option(SHAKETRAJ_BUILD_APPS "Build the shaketraj command-line tool" ON)
option(SHAKETRAJ_BUILD_BENCH "Build the benchmarks" ${_shaketraj_extras})
option(SHAKETRAJ_BUILD_EXAMPLES "Build the embedding example (examples/lab_loop)" ${_shaketraj_extras})
option(SHAKETRAJ_PYTHON "Build the Python module (python/, docs/python.md; needs nanobind)" OFF)
option(SHAKETRAJ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SHAKETRAJ_TSAN "Build with ThreadSanitizer; the tests are the online ones only (scripts/sanitize.sh)" OFF)
option(SHAKETRAJ_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; implies coverage instrumentation)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- dependencies (all Debian packages; see scripts/setup.sh) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Ipopt REQUIRED)
find_package(CSDP REQUIRED)
find_package(ZLIB REQUIRED)  # crc32 of the drive files and of the batch fingerprints
find_package(nlohmann_json 3.10 REQUIRED)  # the JSON value of the result files (io/json.hpp)

set(SHAKETRAJ_WARNINGS -Wall -Wextra -Wpedantic)
if(SHAKETRAJ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SHAKETRAJ_TSAN)
  if(SHAKETRAJ_SANITIZE)
    message(FATAL_ERROR "SHAKETRAJ_TSAN and SHAKETRAJ_SANITIZE exclude each other: build them apart")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(SHAKETRAJ_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SHAKETRAJ_FUZZ needs clang (libFuzzer): configure with CXX=clang++ CC=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# ---- the library ----
# Sources are listed by folder (src/<area>/*.cpp); a new unit is a new file there.
file(GLOB_RECURSE SHAKETRAJ_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")

# The specimen mode counts the solvers are compiled for (docs/models.md, "The specimen"): a
# model's state size is fixed at compile time, so each count 1 .. N is one more compilation
# of every solver (about a minute of CPU time with clang 14: 25 s for the PRONTO of each of the
# two table models, the rest for the transcription and shooting back ends). The limit of 8
# modes (20 states) keeps the solvers' fixed-size workspaces small for a thread's stack: a
# model evaluation's Hessians are nx (nx + 1)^2 doubles, 71 kB at 20 states, and a PRONTO
# backward sweep holds seven of them.
set(SHAKETRAJ_SPECIMEN_MODES_LIMIT 8)
set(SHAKETRAJ_MAX_SPECIMEN_MODES 3 CACHE STRING
    "Most specimen modes the solvers are compiled for (1 to ${SHAKETRAJ_SPECIMEN_MODES_LIMIT})")
if(NOT SHAKETRAJ_MAX_SPECIMEN_MODES MATCHES "^[1-9][0-9]*$"
   OR SHAKETRAJ_MAX_SPECIMEN_MODES GREATER SHAKETRAJ_SPECIMEN_MODES_LIMIT)
  message(FATAL_ERROR "SHAKETRAJ_MAX_SPECIMEN_MODES is '${SHAKETRAJ_MAX_SPECIMEN_MODES}': expected a whole number "
                      "from 1 to ${SHAKETRAJ_SPECIMEN_MODES_LIMIT}")
endif()
set(SHAKETRAJ_SPECIMEN_MODES_LIST "")
foreach(SHAKETRAJ_SPECIMEN_N RANGE 1 ${SHAKETRAJ_MAX_SPECIMEN_MODES})
  string(APPEND SHAKETRAJ_SPECIMEN_MODES_LIST " X(${SHAKETRAJ_SPECIMEN_N})")
  foreach(_base IN ITEMS table valve)
    if(_base STREQUAL "table")
      set(SHAKETRAJ_SPECIMEN_BASE ShaketableModel)
      set(SHAKETRAJ_SPECIMEN_BASE_TEXT "the table")
    else()
      set(SHAKETRAJ_SPECIMEN_BASE ShaketableValveModel)
      set(SHAKETRAJ_SPECIMEN_BASE_TEXT "the table with a spool lag")
    endif()
    set(_unit ${CMAKE_CURRENT_BINARY_DIR}/generated/src/solvers/pronto_specimen_${_base}${SHAKETRAJ_SPECIMEN_N}.cpp)
    configure_file(src/solvers/pronto_specimen.cpp.in ${_unit} @ONLY)
    list(APPEND SHAKETRAJ_SOURCES ${_unit})
  endforeach()
endforeach()
string(STRIP "${SHAKETRAJ_SPECIMEN_MODES_LIST}" SHAKETRAJ_SPECIMEN_MODES_LIST)
set(SHAKETRAJ_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated/include)
configure_file(cmake/specimen_modes.hpp.in ${SHAKETRAJ_GENERATED_INCLUDE}/shaketraj/models/specimen_modes.hpp @ONLY)

add_library(shaketraj ${SHAKETRAJ_SOURCES})
# The parsers and writers (src/io) and the signal routines (src/signal) are small files whose
# compile time is mostly their shared headers (yaml-cpp, nlohmann-json, Eigen): they compile
# several to a unit (unity build). The solver and problem files are template instantiations
# that take their time on their own, and stay one to a unit so that they build in parallel
# (docs/performance.md, "The build").
option(SHAKETRAJ_UNITY_IO "Compile the io and signal sources seven to a unit" ON)
if(SHAKETRAJ_UNITY_IO)
  set_target_properties(shaketraj PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
  foreach(source IN LISTS SHAKETRAJ_SOURCES)
    if(NOT source MATCHES "/src/(io|signal)/")
      set_source_files_properties(${source} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
    endif()
  endforeach()
endif()
add_library(shaketraj::shaketraj ALIAS shaketraj)
target_compile_features(shaketraj PUBLIC cxx_std_20)
target_compile_options(shaketraj PRIVATE ${SHAKETRAJ_WARNINGS})
target_include_directories(shaketraj PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${SHAKETRAJ_GENERATED_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(shaketraj PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(shaketraj
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared
          SUNDIALS::sunmatrixdense_shared
          NLopt::nlopt yaml-cpp Ipopt::Ipopt CSDP::CSDP ZLIB::ZLIB)
set_target_properties(shaketraj PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
                                           EXPORT_NAME shaketraj POSITION_INDEPENDENT_CODE ON)

install(TARGETS shaketraj EXPORT shaketrajTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/shaketraj DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${SHAKETRAJ_GENERATED_INCLUDE}/shaketraj/models/specimen_modes.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shaketraj/models)
install(EXPORT shaketrajTargets NAMESPACE shaketraj::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shaketraj)
configure_package_config_file(cmake/shaketrajConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/shaketrajConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shaketraj)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shaketrajConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shaketrajConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/shaketrajConfigVersion.cmake
              cmake/FindIpopt.cmake cmake/FindCSDP.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shaketraj)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/shaketraj)

if(SHAKETRAJ_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(SHAKETRAJ_BUILD_EXAMPLES)
  add_subdirectory(examples/lab_loop)
endif()
if(SHAKETRAJ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHAKETRAJ_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SHAKETRAJ_FUZZ OR SHAKETRAJ_BUILD_TESTS)
  enable_testing()
  add_subdirectory(fuzz)
endif()
# After enable_testing(): its pytest run is a ctest test (label python).
if(SHAKETRAJ_PYTHON)
  if(NOT SHAKETRAJ_BUILD_APPS)
    message(FATAL_ERROR "SHAKETRAJ_PYTHON needs SHAKETRAJ_BUILD_APPS (the module links the runners of apps/)")
  endif()
  add_subdirectory(python)
endif()
