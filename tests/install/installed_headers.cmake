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

file(REMOVE_RECURSE ${WORK_DIR})
set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_LIST_DIR}/headers -B ${WORK_DIR} -G ${GENERATOR}
                        -DCMAKE_CXX_COMPILER=${CXX} ${launcher} "-DCMAKE_CXX_FLAGS=${FLAGS}"
                        "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}"
                        -DCMAKE_PREFIX_PATH=${PREFIX} -DVERGENCE_PREFIX=${PREFIX}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the header project against ${PREFIX} failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} -j2 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "an installed header does not compile on its own, or the consumer does "
                      "not link (the compiler's message is above)")
endif()
