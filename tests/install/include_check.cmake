# What the install checks share: the installed headers, the quoted includes of files that may
# use only them, and building a consumer project against the prefix (include()d by
# installed_headers.cmake, scenes_public.cmake and hello_build.cmake).

# installed_headers(<var> <prefix>): the headers under <prefix>/include/vergence, relative to it.
function(installed_headers var prefix)
  file(GLOB_RECURSE headers RELATIVE ${prefix}/include/vergence ${prefix}/include/vergence/*.h)
  if(NOT headers)
    message(FATAL_ERROR "no headers installed under ${prefix}/include/vergence: did install_tree run?")
  endif()
  set(${var} ${headers} PARENT_SCOPE)
endfunction()

# includes_outside(<var> <file> <allowed list var> [<allowed prefix regex>]): the `#include "..."`
# of <file> that name neither a header of the allowed list nor one matching the regex.
function(includes_outside var file allowed_var)
  set(outside "")
  file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]+\"")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]+\"([^\"]+)\".*" "\\1" included "${line}")
    if(NOT included IN_LIST ${allowed_var} AND NOT (ARGC GREATER 3 AND included MATCHES "${ARGV3}"))
      list(APPEND outside ${included})
    endif()
  endforeach()
  set(${var} ${outside} PARENT_SCOPE)
endfunction()

# build_consumer(<source> <what> <failure> [<-D arguments>...]): configures <source> into
# WORK_DIR (emptied first) against PREFIX with the caller's CXX, GENERATOR, FLAGS and
# LAUNCHER, and builds it; a failure names <what>, and a build failure says <failure>.
function(build_consumer source what failure)
  file(REMOVE_RECURSE ${WORK_DIR})
  set(launcher "")
  if(LAUNCHER)
    set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${source} -B ${WORK_DIR} -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX}
                          ${launcher} "-DCMAKE_CXX_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${FLAGS}"
                          -DCMAKE_PREFIX_PATH=${PREFIX} ${ARGN}
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "configuring ${what} against ${PREFIX} failed (${rc})")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} -j2 RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${failure} (the compiler's message is above)")
  endif()
endfunction()
