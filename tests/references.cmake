# The repository stands on its own: no file refers to a document that is not in it.
# Comments and docs cite the paper's equation numbers or a page of docs/.
#
# Fails, naming file:line, for
#  - a reference to the planning documents SPEC, STYLE.md or RESEARCH (whole words), or to
#    data beside the repository (../shared, SHAKETRAJ_SHARED_DATA_DIR);
#  - a link to a docs/ page that does not exist, or to a section (#anchor) the page does not
#    have: `docs/<page>.md[#anchor]` anywhere, and `(<page>.md[#anchor])` inside docs/.
# Scanned: include/, src/, apps/, python/, examples/, tests/, docs/, data/ and README.md
# (this file excepted).
# The list of failing files comes last.
#
# Usage: cmake -DSOURCE_DIR=<repository> -P tests/references.cmake
cmake_minimum_required(VERSION 3.25)
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "references.cmake: pass -DSOURCE_DIR=<repository>")
endif()

set(_outside "(^|[^A-Za-z0-9_])(SPEC|RESEARCH)([^A-Za-z0-9_]|$)|STYLE\\.md|\\.\\./shared|SHARED_DATA_DIR")
set(_doclink "docs/([a-z0-9_]+\\.md)(#[a-z0-9_-]+)?")
set(_mdlink "\\]\\(([a-z0-9_]+\\.md)(#[a-z0-9_-]+)?\\)")

file(GLOB_RECURSE _files LIST_DIRECTORIES false RELATIVE "${SOURCE_DIR}"
     "${SOURCE_DIR}/include/*" "${SOURCE_DIR}/src/*" "${SOURCE_DIR}/apps/*" "${SOURCE_DIR}/python/*"
     "${SOURCE_DIR}/examples/*" "${SOURCE_DIR}/tests/*"
     "${SOURCE_DIR}/docs/*" "${SOURCE_DIR}/data/*")
list(FILTER _files EXCLUDE REGEX "__pycache__/")  # Python's bytecode caches beside the sources
list(APPEND _files README.md)
list(REMOVE_ITEM _files tests/references.cmake)
list(SORT _files)

# The anchors of a docs/ page: its headings, as GitHub spells them (lower case, spaces to
# hyphens, punctuation other than - and _ dropped).
function(page_anchors page out)
  set(_a)
  if(EXISTS "${SOURCE_DIR}/docs/${page}")
    file(STRINGS "${SOURCE_DIR}/docs/${page}" _heads REGEX "^#+ ")
    foreach(h IN LISTS _heads)
      string(REGEX REPLACE "^#+ +" "" h "${h}")
      string(TOLOWER "${h}" h)
      string(REGEX REPLACE "[^a-z0-9 _-]" "" h "${h}")
      string(REPLACE " " "-" h "${h}")
      list(APPEND _a "#${h}")
    endforeach()
  endif()
  set(${out} "${_a}" PARENT_SCOPE)
endfunction()

# Checks one link to docs/<page><anchor>; appends a message to `problems` if it is broken.
macro(check_link where page anchor)
  if(NOT EXISTS "${SOURCE_DIR}/docs/${page}")
    list(APPEND _problems "${where}: links to docs/${page}, which does not exist")
  elseif(NOT "${anchor}" STREQUAL "")
    page_anchors("${page}" _anchors)
    if(NOT "${anchor}" IN_LIST _anchors)
      list(APPEND _problems "${where}: links to docs/${page}${anchor}, a section docs/${page} does not have")
    endif()
  endif()
endmacro()

set(_failing)
set(_count 0)
foreach(f IN LISTS _files)
  # Skip what is not text: the scan reads the first bytes for a NUL.
  file(READ "${SOURCE_DIR}/${f}" _head LIMIT 4096 HEX)
  if(_head MATCHES "^(..)*00")
    continue()
  endif()
  file(STRINGS "${SOURCE_DIR}/${f}" _hits REGEX "${_outside}|${_doclink}|${_mdlink}")
  if(NOT _hits)
    continue()
  endif()
  # Line by line, for the numbers (file(STRINGS) would split lines at their semicolons).
  file(READ "${SOURCE_DIR}/${f}" _text)
  string(REPLACE "\\" "/" _text "${_text}")
  string(REPLACE ";" "," _text "${_text}")
  string(REPLACE "[" "<" _text "${_text}")
  string(REPLACE "]" ">" _text "${_text}")
  string(REPLACE "\n" ";" _lines "${_text}")
  set(_problems)
  set(_n 0)
  foreach(line IN LISTS _lines)
    math(EXPR _n "${_n} + 1")
    if(line MATCHES "${_outside}")
      string(STRIP "${line}" _shown)
      list(APPEND _problems "${f}:${_n}: refers to a document outside the repository: ${_shown}")
    endif()
    set(_rest "${line}")
    while(_rest MATCHES "${_doclink}")
      set(_m "${CMAKE_MATCH_0}")
      check_link("${f}:${_n}" "${CMAKE_MATCH_1}" "${CMAKE_MATCH_2}")
      string(FIND "${_rest}" "${_m}" _at)
      string(LENGTH "${_m}" _len)
      math(EXPR _at "${_at} + ${_len}")
      string(SUBSTRING "${_rest}" ${_at} -1 _rest)
    endwhile()
    if(f MATCHES "^docs/")
      set(_rest "${line}")
      while(_rest MATCHES ">\\(([a-z0-9_]+\\.md)(#[a-z0-9_-]+)?\\)")
        set(_m "${CMAKE_MATCH_0}")
        check_link("${f}:${_n}" "${CMAKE_MATCH_1}" "${CMAKE_MATCH_2}")
        string(FIND "${_rest}" "${_m}" _at)
        string(LENGTH "${_m}" _len)
        math(EXPR _at "${_at} + ${_len}")
        string(SUBSTRING "${_rest}" ${_at} -1 _rest)
      endwhile()
    endif()
  endforeach()
  if(_problems)
    list(APPEND _failing "${f}")
    foreach(p IN LISTS _problems)
      message(SEND_ERROR "${p}")
      math(EXPR _count "${_count} + 1")
    endforeach()
  endif()
endforeach()

list(LENGTH _files _nfiles)
if(_failing)
  list(LENGTH _failing _nfailing)
  list(JOIN _failing "\n  " _shown)
  message(FATAL_ERROR "references: ${_count} problem(s) in ${_nfailing} of ${_nfiles} files:\n  ${_shown}")
endif()
message(STATUS "references: ${_nfiles} files, none refers outside the repository, every docs/ link resolves")
