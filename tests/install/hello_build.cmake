cmake_minimum_required(VERSION 3.25)
# examples/hello configured and built against the installed tree as its README says:
# find_package(Vergence) with CMAKE_PREFIX_PATH at the prefix, nothing of the source tree or the
# build on its paths. Its build folder is where hello_app's tests and hello_replay find it.
# Run as:
#   cmake -DPREFIX=<prefix> -DSOURCE=<examples/hello> -DWORK_DIR=<build folder> -DCXX=<c++>
#         -DGENERATOR=<cmake generator> [-DLAUNCHER=ccache] [-DFLAGS=<flags>] -P hello_build.cmake
include(${CMAKE_CURRENT_LIST_DIR}/include_check.cmake)
build_consumer(${SOURCE} "examples/hello" "building examples/hello against ${PREFIX} failed"
               -DCMAKE_BUILD_TYPE=Release -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
# The package it found must be the installed one.
file(STRINGS ${WORK_DIR}/CMakeCache.txt dir REGEX "^Vergence_DIR:")
string(FIND "${dir}" "${PREFIX}/" at)
if(NOT at GREATER -1)
  message(FATAL_ERROR "examples/hello found Vergence outside the prefix: ${dir}")
endif()
