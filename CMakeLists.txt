cmake_minimum_required(VERSION 3.25)
project(vergence VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Stereoscopic VR runtime with real device I/O")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/vergence.cmake)

# ---- Dependencies: Debian 12 packages, installed by bootstrap.sh ---------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(X11 REQUIRED IMPORTED_TARGET x11)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
pkg_check_modules(UDEV REQUIRED IMPORTED_TARGET libudev)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
pkg_check_modules(OPENAL REQUIRED IMPORTED_TARGET openal)
pkg_check_modules(MPI REQUIRED IMPORTED_TARGET ompi-c)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(OpenXR CONFIG REQUIRED)

# ---- The module DAG of docs/DESIGN.md ("Layout"), enforced at configure time ---------------
# A module may link only the modules listed here; vergence_module() refuses anything else,
# and the ctest test `module_includes` checks that every #include follows the same table.
vergence_allow(base)
vergence_allow(stereo)
vergence_allow(devices base)
vergence_allow(runtime base stereo)
vergence_allow(interaction stereo runtime)
vergence_allow(sims/devices base devices)
vergence_allow(application base stereo devices runtime interaction sims/devices)
vergence_allow(sims/scenes base runtime interaction application)
vergence_allow(app base stereo devices runtime interaction sims/devices application sims/scenes)

add_subdirectory(base)
add_subdirectory(stereo)
add_subdirectory(devices)
add_subdirectory(runtime)
add_subdirectory(interaction)
add_subdirectory(sims/devices)
add_subdirectory(application)
add_subdirectory(sims/scenes)
add_subdirectory(app)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# What `cmake --install` puts under the prefix: after every module, so that each is known.
include(cmake/install.cmake)
