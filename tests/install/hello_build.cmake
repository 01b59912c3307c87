cmake_minimum_required(VERSION 3.25)
# examples/hello configured and built against the installed tree as its README says:
# find_package(Vergence) with CMAKE_PREFIX_PATH at the prefix, nothing of the source tree or the
# build on its paths. Its build folder is where hello_app's tests and hello_replay find it.
# Run as:
#   cmake -DPREFIX=<prefix> -DSOURCE=<examples/hello> -DWORK_DIR=<build folder> -DCXX=<c++>
#         -DGENERATOR=<cmake generator> [-DLAUNCHER=ccache] [-DFLAGS=<flags>] -P hello_build.cmake
file(REMOVE_RECURSE ${WORK_DIR})
set(launcher "")
if(LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE} -B ${WORK_DIR} -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release
                        -DCMAKE_CXX_COMPILER=${CXX} ${launcher} "-DCMAKE_CXX_FLAGS=${FLAGS}"
                        "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}" -DCMAKE_PREFIX_PATH=${PREFIX}
                        -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring examples/hello against ${PREFIX} failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} -j2 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building examples/hello against ${PREFIX} failed (the compiler's message is above)")
endif()
# The package it found must be the installed one.
file(STRINGS ${WORK_DIR}/CMakeCache.txt dir REGEX "^Vergence_DIR:")
string(FIND "${dir}" "${PREFIX}/" at)
if(NOT at GREATER -1)
  message(FATAL_ERROR "examples/hello found Vergence outside the prefix: ${dir}")
endif()
