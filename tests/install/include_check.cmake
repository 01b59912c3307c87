# What the install checks share: the installed headers, and the quoted includes of files that
# may use only them (include()d by installed_headers.cmake and scenes_public.cmake).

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
