cmake_minimum_required(VERSION 3.25)
# Two checks of the headers installed under PREFIX/include/vergence:
# 1. every `#include "..."` in an installed header names another installed header (an
#    internal header is not installed, so a public header that includes one is unusable);
# 2. every installed header compiles alone, in a translation unit of its own, against the
#    installed tree only (the project in headers/, which also links a find_package consumer).
# Run as:
#   cmake -DPREFIX=<prefix> -DWORK_DIR=<scratch> -DCXX=<c++> -DGENERATOR=<cmake generator>
#         [-DLAUNCHER=ccache]
#         [-DFLAGS=<compile and link flags>]
#         -P installed_headers.cmake
include(${CMAKE_CURRENT_LIST_DIR}/include_check.cmake)
set(include_dir ${PREFIX}/include/vergence)
installed_headers(headers ${PREFIX})
set(bad "")
foreach(header IN LISTS headers)
  includes_outside(outside ${include_dir}/${header} headers)
  foreach(included IN LISTS outside)
    string(APPEND bad "\n  ${header} includes \"${included}\", which is not installed (internal, "
                      "or missing from its module's PUBLIC_HEADERS)")
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "installed headers include headers that are not installed:${bad}")
endif()

build_consumer(${CMAKE_CURRENT_LIST_DIR}/headers "the header project"
               "an installed header does not compile on its own, or the consumer does not link"
               -DVERGENCE_PREFIX=${PREFIX})
