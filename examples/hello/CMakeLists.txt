# hello: an application of your own on an installed Vergence (README.md beside this file).
cmake_minimum_required(VERSION 3.25)
project(hello LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Vergence 0.1 REQUIRED)

add_executable(hello hello.cpp)
target_link_libraries(hello PRIVATE Vergence::vergence)

# The integration test of your own program: a session of hello recorded once with a scripted
# hand and controller (tests/session, made by the commands in README.md) replays through
# today's hello, and every frame's outputs (head pose, controller channels, frame hash) must
# equal what was recorded.
include(CTest)
if(BUILD_TESTING)
  add_test(NAME hello_replay
           COMMAND hello replay ${CMAKE_CURRENT_SOURCE_DIR}/tests/session --max-speed
                   --check ${CMAKE_CURRENT_SOURCE_DIR}/tests/session/expected.json
                   --headless --no-frames --out ${CMAKE_CURRENT_BINARY_DIR}/replay-out)
endif()
