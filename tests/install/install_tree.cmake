cmake_minimum_required(VERSION 3.25)
# Installs the build BUILD_DIR into PREFIX, removed first so that nothing from an earlier run
# (a header since made internal) is left there. Run as:
#   cmake -DPREFIX=<dir> -DBUILD_DIR=<build> -P install_tree.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                OUTPUT_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed (${rc})")
endif()
