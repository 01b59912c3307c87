cmake_minimum_required(VERSION 3.25)
# Builds pkg_config_main.cpp with `pkg-config --cflags --libs --static vergence` from the
# installed PREFIX/LIBDIR/pkgconfig alone, runs it, and checks that it prints the version. Run as:
#   cmake -DPREFIX=<prefix> -DLIBDIR=<lib> -DVERSION=<x.y.z> -DWORK_DIR=<scratch> -DCXX=<c++>
#         [-DFLAGS=<compile and link flags>] -P installed_pkg_config.cmake
find_program(PKG_CONFIG pkg-config REQUIRED)
set(ENV{PKG_CONFIG_PATH} ${PREFIX}/${LIBDIR}/pkgconfig)
execute_process(COMMAND ${PKG_CONFIG} --cflags --libs --static vergence
                OUTPUT_VARIABLE pc_flags ERROR_VARIABLE error RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pkg-config --cflags --libs --static vergence failed: ${error}")
endif()
message(STATUS "pkg-config: ${pc_flags}")
separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(program ${WORK_DIR}/pkg_config_main)
execute_process(COMMAND ${CXX} -std=c++20 ${CMAKE_CURRENT_LIST_DIR}/pkg_config_main.cpp ${FLAGS} -o ${program} ${pc_flags}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "compiling and linking with vergence.pc's flags failed (the compiler's message is above)")
endif()
execute_process(COMMAND ${program} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT out STREQUAL "vergence ${VERSION}, box of 12 triangles\n")
  message(FATAL_ERROR "the program printed '${out}' (exit ${rc}); expected 'vergence ${VERSION}, box of 12 triangles'")
endif()
