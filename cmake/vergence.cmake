# Build helpers shared by every module: warnings, sanitizers, and the module table.

include(GNUInstallDirs)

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

# vergence_module(<name> SOURCES ... [MODULES <vergence modules>] [LIBS <other libraries>]
#                 [PRIVATE_LIBS <other libraries>] [PUBLIC_HEADERS <headers> | INSTALLED])
# defines the static library vergence_<name> (a '/' in the name becomes '_': sims/devices is
# vergence_sims_devices). Headers sit beside their sources and are included from the
# repository root.
# PUBLIC_HEADERS (paths relative to the module folder) makes the module part of the installed
# package (cmake/install.cmake): its library, exported as Vergence::<name> (sims/devices is
# Vergence::sims_devices), and exactly those headers, under include/vergence/<name>/. A header
# that is not in the source folder is looked for in the generated tree
# (${PROJECT_BINARY_DIR}/generated/<name>/, where configure_file writes base/version.h).
# INSTALLED installs the library with no headers, for a module that an installed module links
# but whose headers no public header includes.
function(vergence_module name)
  cmake_parse_arguments(M "INSTALLED" "" "SOURCES;MODULES;LIBS;PRIVATE_LIBS;PUBLIC_HEADERS" ${ARGN})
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
  # The source tree while building, include/vergence once installed: installed headers
  # include each other by the same "module/file.h" paths.
  set(include_dirs $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/vergence>)
  if(M_SOURCES)
    add_library(${target} STATIC ${M_SOURCES})
    target_include_directories(${target} PUBLIC ${include_dirs})
    # The warning flags are this build's choice, not a consumer's: kept out of the export.
    target_link_libraries(${target} PUBLIC ${module_targets} ${M_LIBS}
                          PRIVATE $<BUILD_INTERFACE:vergence_warnings> ${M_PRIVATE_LIBS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${include_dirs})
    target_link_libraries(${target} INTERFACE ${module_targets} ${M_LIBS})
  endif()
  if(M_PUBLIC_HEADERS OR M_INSTALLED)
    vergence_install_module(${name} ${target} "${module_targets}" "${M_PUBLIC_HEADERS}")
  endif()
endfunction()

# vergence_install_module(<name> <target> <module targets it links> <public headers>): the
# install rules of one module, and its row in the package's module list (VERGENCE_INSTALLED,
# with VERGENCE_LINKS_<target>, read by cmake/install.cmake).
function(vergence_install_module name target module_targets headers)
  string(REGEX REPLACE "^vergence_" "" export_name ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
  add_library(Vergence::${export_name} ALIAS ${target})
  install(TARGETS ${target} EXPORT VergenceTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  foreach(header IN LISTS headers)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${header})
      set(file ${CMAKE_CURRENT_SOURCE_DIR}/${header})
    elseif(EXISTS ${PROJECT_BINARY_DIR}/generated/${name}/${header})
      set(file ${PROJECT_BINARY_DIR}/generated/${name}/${header})
    else()
      message(FATAL_ERROR "module '${name}': public header '${header}' is neither in "
                          "${CMAKE_CURRENT_SOURCE_DIR} nor generated in ${PROJECT_BINARY_DIR}/generated/${name}")
    endif()
    get_filename_component(subdir ${header} DIRECTORY)
    install(FILES ${file} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vergence/${name}/${subdir})
  endforeach()
  set_property(GLOBAL APPEND PROPERTY VERGENCE_INSTALLED ${target})
  set_property(GLOBAL PROPERTY VERGENCE_LINKS_${target} ${module_targets})
endfunction()
