cmake_minimum_required(VERSION 3.25)
# A user's project against an installed Vergence (tests/install/installed_headers.cmake
# configures it with CMAKE_PREFIX_PATH=<prefix>): one translation unit per installed header,
# holding that #include and nothing else, and a program linked with Vergence::vergence.
project(vergence_installed_headers LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Vergence REQUIRED)

# The headers must come from the install: every include folder of a Vergence target lies under
# the prefix (VERGENCE_PREFIX), or a header missing from the install could be found in
# Vergence's source tree instead.
get_target_property(modules Vergence::vergence INTERFACE_LINK_LIBRARIES)
foreach(t Vergence::vergence ${modules})
  get_target_property(dirs ${t} INTERFACE_INCLUDE_DIRECTORIES)
  foreach(dir IN LISTS dirs)
    cmake_path(IS_PREFIX VERGENCE_PREFIX "${dir}" NORMALIZE inside)
    if(dir AND NOT inside)
      message(FATAL_ERROR "${t} has an include folder outside the install ${VERGENCE_PREFIX}: ${dir}")
    endif()
  endforeach()
endforeach()

get_target_property(include_dirs Vergence::base INTERFACE_INCLUDE_DIRECTORIES)
list(GET include_dirs 0 include_dir)
file(GLOB_RECURSE headers RELATIVE ${include_dir} ${include_dir}/*.h)
set(units "")
foreach(header IN LISTS headers)
  string(MAKE_C_IDENTIFIER ${header} name)
  set(unit ${CMAKE_CURRENT_BINARY_DIR}/units/${name}.cpp)
  file(CONFIGURE OUTPUT ${unit} CONTENT "#include \"${header}\"\n")
  list(APPEND units ${unit})
endforeach()
add_library(installed_headers OBJECT ${units})
target_link_libraries(installed_headers PRIVATE Vergence::vergence)
# Warnings in the headers count: their folder is not taken as a system one (-isystem), as an
# imported target's would be by default.
set_target_properties(installed_headers PROPERTIES NO_SYSTEM_FROM_IMPORTED ON)
target_compile_options(installed_headers PRIVATE -Wall -Wextra -Wpedantic -Werror)

add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE Vergence::vergence)
