cmake_minimum_required(VERSION 3.25)
# The install under PREFIX: the package version file answers for VERSION, the executable,
# the udev rule and vergence.pc are there, and internal headers are not. Run as:
#   cmake -DPREFIX=<prefix> -DLIBDIR=<lib> -DVERSION=<x.y.z> -P installed_layout.cmake
set(errors "")

set(version_file ${PREFIX}/${LIBDIR}/cmake/Vergence/VergenceConfigVersion.cmake)
if(NOT EXISTS ${version_file})
  string(APPEND errors "\n  no ${version_file}")
else()
  # What find_package(Vergence ${VERSION} EXACT) asks the file.
  set(PACKAGE_FIND_VERSION ${VERSION})
  string(REPLACE "." ";" parts ${VERSION})
  list(GET parts 0 PACKAGE_FIND_VERSION_MAJOR)
  list(GET parts 1 PACKAGE_FIND_VERSION_MINOR)
  list(GET parts 2 PACKAGE_FIND_VERSION_PATCH)
  set(CMAKE_SIZEOF_VOID_P 8)
  include(${version_file})
  if(NOT PACKAGE_VERSION STREQUAL VERSION OR NOT PACKAGE_VERSION_EXACT)
    string(APPEND errors "\n  ${version_file} reports version '${PACKAGE_VERSION}', not the project's ${VERSION}")
  endif()
endif()

foreach(file bin/vergence lib/udev/rules.d/70-vergence.rules ${LIBDIR}/pkgconfig/vergence.pc
             ${LIBDIR}/cmake/Vergence/VergenceConfig.cmake include/vergence/base/version.h
             include/vergence/runtime/scene/scene.h)
  if(NOT EXISTS ${PREFIX}/${file})
    string(APPEND errors "\n  ${file} is not installed")
  endif()
endforeach()
# Internal: a HID driver's device, the application's commands, the renderer.
foreach(file include/vergence/devices/hid/hid_device.h include/vergence/app
             include/vergence/runtime/render/renderer.h)
  if(EXISTS ${PREFIX}/${file})
    string(APPEND errors "\n  ${file} is installed, but it is internal")
  endif()
endforeach()
file(GLOB_RECURSE tests ${PREFIX}/*test* ${PREFIX}/*bench* ${PREFIX}/*fuzz*)
foreach(file IN LISTS tests)
  string(APPEND errors "\n  ${file}: tests, benchmarks and fuzzers are not installed")
endforeach()

if(errors)
  message(FATAL_ERROR "the install under ${PREFIX} is wrong:${errors}")
endif()
