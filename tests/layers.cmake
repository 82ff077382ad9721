# Layers depend one way: a file may include a header of its own layer or of a lower one,
# never of a higher one. Ranks (CONTRIBUTING.md, docs/design.md):
#   models 0; core 1; solvers, signal, control 2; problems 3; io 4; apps 5.
# A file has the rank of its folder: include/shaketraj/<layer>/, src/<layer>/ (private
# headers there too, e.g. src/io/yaml_node.hpp is io), apps/ is apps. An include names its
# layer by its first folder: "shaketraj/<layer>/..." (public) or "<layer>/..." (private,
# from src/). Each violation is printed as file:line: the include and both layers.
#
# Usage: cmake -DSOURCE_DIR=<repository> -P tests/layers.cmake
cmake_minimum_required(VERSION 3.25)
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "layers.cmake: pass -DSOURCE_DIR=<repository>")
endif()

set(_rank_models 0)
set(_rank_core 1)
set(_rank_solvers 2)
set(_rank_signal 2)
set(_rank_control 2)
set(_rank_problems 3)
set(_rank_io 4)
set(_rank_apps 5)

# Known violations, as "file -> included header" (paths from the repository root); an
# entry that no longer occurs is an error too, so the list cannot go stale. Empty: every
# include runs from a higher layer to a lower one.
set(ALLOWED)

file(GLOB_RECURSE _files LIST_DIRECTORIES false RELATIVE "${SOURCE_DIR}"
     "${SOURCE_DIR}/include/shaketraj/*.hpp" "${SOURCE_DIR}/src/*.hpp" "${SOURCE_DIR}/src/*.cpp"
     "${SOURCE_DIR}/apps/*.hpp" "${SOURCE_DIR}/apps/*.cpp")
list(SORT _files)

set(_violations 0)
set(_allowed_seen)
set(_checked 0)
foreach(f IN LISTS _files)
  if(f MATCHES "^include/shaketraj/([a-z_]+)/")
    set(_layer "${CMAKE_MATCH_1}")
  elseif(f MATCHES "^src/([a-z_]+)/")
    set(_layer "${CMAKE_MATCH_1}")
  elseif(f MATCHES "^apps/")
    set(_layer apps)
  else()
    message(SEND_ERROR "${f}: not in a layer folder (include/shaketraj/<layer>/, src/<layer>/ or apps/)")
    math(EXPR _violations "${_violations} + 1")
    continue()
  endif()
  if(NOT DEFINED _rank_${_layer})
    message(SEND_ERROR "${f}: unknown layer '${_layer}' (add its rank to tests/layers.cmake)")
    math(EXPR _violations "${_violations} + 1")
    continue()
  endif()
  set(_own ${_rank_${_layer}})
  # One list element per line (file(STRINGS) would split lines at their semicolons).
  file(READ "${SOURCE_DIR}/${f}" _text)
  string(REPLACE "\\" "/" _text "${_text}")
  string(REPLACE ";" "," _text "${_text}")
  string(REPLACE "[" "(" _text "${_text}")
  string(REPLACE "]" ")" _text "${_text}")
  string(REPLACE "\n" ";" _lines "${_text}")
  set(_n 0)
  foreach(line IN LISTS _lines)
    math(EXPR _n "${_n} + 1")
    if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*[\"<]([^\">]+)[\">]")
      continue()
    endif()
    set(_inc "${CMAKE_MATCH_1}")
    set(_to "")
    if(_inc MATCHES "^shaketraj/([a-z_]+)/")
      set(_to "${CMAKE_MATCH_1}")
    elseif(_inc MATCHES "^([a-z_]+)/")
      if(DEFINED _rank_${CMAKE_MATCH_1})
        set(_to "${CMAKE_MATCH_1}")  # a private header of src/<layer>/
      endif()
    endif()
    if(_to STREQUAL "")
      continue()  # the standard library, a dependency (Eigen/, cvodes/, ...), or a header beside the file
    endif()
    math(EXPR _checked "${_checked} + 1")
    if(NOT DEFINED _rank_${_to})
      message(SEND_ERROR "${f}:${_n}: includes ${_inc} of unknown layer '${_to}'")
      math(EXPR _violations "${_violations} + 1")
    elseif(${_rank_${_to}} GREATER ${_own})
      set(_key "${f} -> ${_inc}")
      if(_key IN_LIST ALLOWED)
        list(APPEND _allowed_seen "${_key}")
        message(STATUS "allowed for now: ${f}:${_n}: ${_layer} (rank ${_own}) includes ${_inc} (${_to}, rank ${_rank_${_to}})")
      else()
        message(SEND_ERROR "${f}:${_n}: ${_layer} (rank ${_own}) includes ${_inc} (${_to}, rank ${_rank_${_to}})")
        math(EXPR _violations "${_violations} + 1")
      endif()
    endif()
  endforeach()
endforeach()

foreach(a IN LISTS ALLOWED)
  if(NOT a IN_LIST _allowed_seen)
    message(SEND_ERROR "allow-list entry no longer occurs, remove it from tests/layers.cmake: ${a}")
    math(EXPR _violations "${_violations} + 1")
  endif()
endforeach()

list(LENGTH _files _nfiles)
if(_violations GREATER 0)
  message(FATAL_ERROR "layers: ${_violations} problem(s) in ${_nfiles} files (above)")
endif()
message(STATUS "layers: ${_nfiles} files, ${_checked} project includes, all one way")
