cmake_minimum_required(VERSION 3.25)
# The demo scenes are applications on the public API: every #include "..." in sims/scenes/
# names an installed header or one of sims/scenes' own.
# Run as: cmake -DPREFIX=<prefix> -DSOURCE_DIR=<source tree> -P scenes_public.cmake
include(${CMAKE_CURRENT_LIST_DIR}/include_check.cmake)
installed_headers(installed ${PREFIX})
file(GLOB files ${SOURCE_DIR}/sims/scenes/*.cpp ${SOURCE_DIR}/sims/scenes/*.h)
set(bad "")
foreach(file IN LISTS files)
  includes_outside(outside ${file} installed "^sims/scenes/")
  foreach(included IN LISTS outside)
    string(APPEND bad "\n  ${file} includes \"${included}\", which is not public")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "the demo scenes reach past the public API:${bad}")
endif()
