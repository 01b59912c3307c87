# The installed package: the umbrella target Vergence::vergence, the CMake package
# (lib/cmake/Vergence) and the pkg-config file (lib/pkgconfig/vergence.pc). The modules
# install themselves (vergence_module(... PUBLIC_HEADERS ...), cmake/vergence.cmake); this file
# is included at the end of the top-level CMakeLists.txt, once every module has been defined,
# so that a module added later is in the umbrella and in vergence.pc without a change here.
include(CMakePackageConfigHelpers)

set(VERGENCE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Vergence)

# vergence_link_order(<out>): the installed module targets, each before the modules it links
# (the order a static link line needs). Fails when an installed module links one that is not
# installed: the package could not be linked.
function(vergence_link_order out)
  get_property(installed GLOBAL PROPERTY VERGENCE_INSTALLED)
  set(order "")
  set(done "")
  foreach(t IN LISTS installed)
    vergence_visit_module(${t})
  endforeach()
  # Post-order puts every module after what it links; reversed, before.
  list(REVERSE order)
  set(${out} ${order} PARENT_SCOPE)
endfunction()

# Depth-first step of vergence_link_order: appends <t> to the caller's `order` once all it
# links is there.
function(vergence_visit_module t)
  if(t IN_LIST done)
    return()
  endif()
  list(APPEND done ${t})
  get_property(links GLOBAL PROPERTY VERGENCE_LINKS_${t})
  foreach(dep IN LISTS links)
    if(NOT dep IN_LIST installed)
      message(FATAL_ERROR "${t} is installed but links ${dep}, which is not: give ${dep}'s "
                          "vergence_module() PUBLIC_HEADERS or INSTALLED")
    endif()
    vergence_visit_module(${dep})
  endforeach()
  list(APPEND order ${t})
  set(done ${done} PARENT_SCOPE)
  set(order ${order} PARENT_SCOPE)
endfunction()

function(vergence_install_package)
  vergence_link_order(modules)

  # Vergence::vergence: every installed module, for an application that wants them all.
  add_library(vergence_package INTERFACE)
  set_target_properties(vergence_package PROPERTIES EXPORT_NAME vergence)
  target_link_libraries(vergence_package INTERFACE ${modules})
  add_library(Vergence::vergence ALIAS vergence_package)
  install(TARGETS vergence_package EXPORT VergenceTargets)

  install(EXPORT VergenceTargets NAMESPACE Vergence:: DESTINATION ${VERGENCE_CMAKE_DIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/VergenceConfig.cmake.in
                                ${PROJECT_BINARY_DIR}/package/VergenceConfig.cmake
                                INSTALL_DESTINATION ${VERGENCE_CMAKE_DIR})
  # SameMajorVersion: a request for 0.1 accepts 0.x from 0.1 on but not 1.0, since a new major
  # version is where the API may break; AnyNewerVersion would hand a 0.1 application a 1.x
  # package it may not compile against.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/package/VergenceConfigVersion.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/package/VergenceConfig.cmake
                ${PROJECT_BINARY_DIR}/package/VergenceConfigVersion.cmake
          DESTINATION ${VERGENCE_CMAKE_DIR})

  # vergence.pc: -l flags in link order. The prefix is found from the file's own place
  # (${pcfiledir}), as the CMake package finds its own, so `cmake --install --prefix P` for
  # any P gives a correct file.
  set(libs "")
  foreach(t IN LISTS modules)
    string(APPEND libs " -l${t}")
  endforeach()
  file(RELATIVE_PATH pc_to_prefix ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig
       ${CMAKE_INSTALL_PREFIX})
  string(REGEX REPLACE "/$" "" pc_to_prefix "${pc_to_prefix}")
  set(VERGENCE_PC_PREFIX "\${pcfiledir}/${pc_to_prefix}")
  set(VERGENCE_PC_LIBS "${libs}")
  configure_file(${PROJECT_SOURCE_DIR}/cmake/vergence.pc.in ${PROJECT_BINARY_DIR}/package/vergence.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/package/vergence.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

  # udev's rules folder is lib/udev/rules.d on every architecture (not the multiarch libdir).
  install(FILES ${PROJECT_SOURCE_DIR}/udev/70-vergence.rules DESTINATION lib/udev/rules.d)
endfunction()

vergence_install_package()
