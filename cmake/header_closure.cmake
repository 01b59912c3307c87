cmake_minimum_required(VERSION 3.25)
# Prints the include closure of a set of headers: every header reached from the seeds through
# `#include "..."` lines (paths from the repository root), one per line, sorted. This is how
# the PUBLIC_HEADERS lists in the module CMakeLists.txt files were chosen (docs/ARCHITECTURE.md,
# "Installing"). A seed under application/ that does not exist yet is skipped with a note.
# Run as:
#   cmake -DSOURCE_DIR=<repo> "-DSEEDS=base/result.h;stereo/rig.h" -P cmake/header_closure.cmake
if(NOT SOURCE_DIR OR NOT SEEDS)
  message(FATAL_ERROR "usage: cmake -DSOURCE_DIR=<repo> -DSEEDS=<header;...> -P header_closure.cmake")
endif()
set(closure "")
set(frontier ${SEEDS})
while(frontier)
  list(POP_FRONT frontier header)
  if(header IN_LIST closure)
    continue()
  endif()
  if(header STREQUAL "base/version.h")
    # Generated from base/version.h.in; it includes nothing.
    list(APPEND closure ${header})
    continue()
  endif()
  if(NOT EXISTS ${SOURCE_DIR}/${header})
    message(NOTICE "skipped (not in this tree): ${header}")
    continue()
  endif()
  list(APPEND closure ${header})
  file(STRINGS ${SOURCE_DIR}/${header} lines REGEX "^[ \t]*#[ \t]*include[ \t]+\"")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]+\"([^\"]+)\".*" "\\1" included "${line}")
    list(APPEND frontier ${included})
  endforeach()
endwhile()
list(SORT closure)
foreach(header IN LISTS closure)
  message(NOTICE "${header}")
endforeach()
