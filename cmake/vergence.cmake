# Build helpers shared by every module: warnings, sanitizers, and the module table.

option(VERGENCE_WERROR "Treat compiler warnings as errors" OFF)
option(VERGENCE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_library(vergence_warnings INTERFACE)
target_compile_options(vergence_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor $<$<BOOL:${VERGENCE_WERROR}>:-Werror>)
# g++ 12 at -O3 warns falsely about std::string concatenation (GCC bug 105329, -Wrestrict
# inside char_traits.h).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(vergence_warnings INTERFACE -Wno-restrict)
endif()

if(VERGENCE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# vergence_allow(<module> [<module it may link> ...]): one row of the DAG.
function(vergence_allow name)
  set_property(GLOBAL PROPERTY VERGENCE_ALLOWED_${name} "${ARGN}")
  set_property(GLOBAL APPEND PROPERTY VERGENCE_ALL_MODULES ${name})
endfunction()

# vergence_module(<name> SOURCES ... [MODULES <vergence modules>] [LIBS <other libraries>])
# defines the static library vergence_<name> (a '/' in the name becomes '_': sims/devices is
# vergence_sims_devices). Headers sit beside their sources and are included from the
# repository root.
function(vergence_module name)
  cmake_parse_arguments(M "" "" "SOURCES;MODULES;LIBS;PRIVATE_LIBS" ${ARGN})
  get_property(allowed GLOBAL PROPERTY VERGENCE_ALLOWED_${name})
  get_property(known GLOBAL PROPERTY VERGENCE_ALL_MODULES)
  if(NOT name IN_LIST known)
    message(FATAL_ERROR "module '${name}' is not in the module table (CMakeLists.txt)")
  endif()
  foreach(dep IN LISTS M_MODULES)
    if(NOT dep IN_LIST allowed)
      message(FATAL_ERROR "module '${name}' may not depend on '${dep}': "
                          "the module DAG allows only: ${allowed}")
    endif()
  endforeach()
  list(TRANSFORM M_MODULES REPLACE "/" "_" OUTPUT_VARIABLE module_targets)
  list(TRANSFORM module_targets PREPEND vergence_)
  string(REPLACE "/" "_" target vergence_${name})
  if(M_SOURCES)
    add_library(${target} STATIC ${M_SOURCES})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} PUBLIC ${module_targets} ${M_LIBS}
                          PRIVATE vergence_warnings ${M_PRIVATE_LIBS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} INTERFACE ${module_targets} ${M_LIBS})
  endif()
endfunction()
