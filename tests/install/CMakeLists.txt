# The installed package, as a user sees it (label install): `install_tree` installs this build
# into a scratch prefix (the fixture vergence_install); the others read only that prefix.
set(prefix ${VERGENCE_SCRATCH}/install/install-prefix)
set(check -DPREFIX=${prefix} -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DVERSION=${PROJECT_VERSION})
# An ASan build's libraries need the sanitizer runtimes in whatever links them.
set(flags "")
if(VERGENCE_SANITIZE)
  set(flags -fsanitize=address,undefined)
endif()

add_test(NAME install_tree
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${prefix} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_tree.cmake)
set_tests_properties(install_tree PROPERTIES FIXTURES_SETUP vergence_install)

# Every installed header compiles alone against the installed tree, includes only installed
# headers, and a find_package(Vergence) consumer links.
add_test(NAME installed_headers
         COMMAND ${CMAKE_COMMAND} ${check} -DWORK_DIR=${VERGENCE_SCRATCH}/install/installed_headers
                 -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} "-DFLAGS=${flags}"
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/installed_headers.cmake)
# pkg-config --cflags --libs --static vergence builds and links a program that prints the
# version.
add_test(NAME installed_pkg_config
         COMMAND ${CMAKE_COMMAND} ${check} -DWORK_DIR=${VERGENCE_SCRATCH}/install/installed_pkg_config
                 -DCXX=${CMAKE_CXX_COMPILER} "-DFLAGS=${flags}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/installed_pkg_config.cmake)
# The package's version file and what the install leaves out.
add_test(NAME installed_layout
         COMMAND ${CMAKE_COMMAND} ${check} -P ${CMAKE_CURRENT_SOURCE_DIR}/installed_layout.cmake)
# The demo scenes use nothing but the installed headers.
add_test(NAME scenes_use_the_public_api
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${prefix} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/scenes_public.cmake)
set_tests_properties(installed_headers installed_pkg_config installed_layout scenes_use_the_public_api PROPERTIES
                     FIXTURES_REQUIRED vergence_install)
set_tests_properties(install_tree installed_headers installed_pkg_config installed_layout scenes_use_the_public_api
                     PROPERTIES LABELS install)

# examples/hello, a user's program, built against the installed tree (the fixture hello_built)
# and run as its user would: its frames and its scripted drag (tests/integration/
# hello_app_test.cpp), and its own ctest, which replays its committed session with --check.
set(hello_build ${VERGENCE_SCRATCH}/install/hello-build)
add_test(NAME hello_build
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${prefix} -DSOURCE=${PROJECT_SOURCE_DIR}/examples/hello
                 -DWORK_DIR=${hello_build} -DCXX=${CMAKE_CXX_COMPILER} -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 "-DFLAGS=${flags}" "-DGENERATOR=${CMAKE_GENERATOR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/hello_build.cmake)
set_tests_properties(hello_build PROPERTIES FIXTURES_REQUIRED vergence_install FIXTURES_SETUP hello_built
                     LABELS install)
add_test(NAME hello_replay COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${hello_build} --output-on-failure)
set_tests_properties(hello_replay PROPERTIES FIXTURES_REQUIRED hello_built LABELS install)
add_executable(integration_hello ${PROJECT_SOURCE_DIR}/tests/integration/hello_app_test.cpp)
target_link_libraries(integration_hello PRIVATE vergence_runtime nlohmann_json::nlohmann_json vergence_test_support
                      GTest::gtest_main vergence_warnings)
target_compile_definitions(integration_hello PRIVATE HELLO_BIN="${hello_build}/hello"
                           VERGENCE_MPIRUN="${VERGENCE_MPIRUN}")
add_dependencies(integration_hello vergence)
gtest_discover_tests(integration_hello DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS install FIXTURES_REQUIRED hello_built)
