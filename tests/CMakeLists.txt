# Tests mirror the modules: unit/<module>, integration/ (the CLI, rendering, the window,
# record and replay), replay/ (recorded sessions), bench/ (benchmarks, not run by ctest).
# Labels: render (needs an OpenGL context), window (needs Xvfb), replay (records and replays
# sessions through the CLI), cli. Environment-bound tests skip with a reason, never pass
# silently.
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

set(VERGENCE_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)

add_library(vergence_test_support STATIC support/process.cpp)
target_include_directories(vergence_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(vergence_test_support PRIVATE
  VERGENCE_BIN="$<TARGET_FILE:vergence>" VERGENCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VERGENCE_SCRATCH_DIR="${VERGENCE_SCRATCH}")
target_link_libraries(vergence_test_support PRIVATE vergence_warnings)

# vergence_test(<name> SOURCES ... LIBS ... [LABELS ...]): one gtest executable, each test
# case registered with ctest.
function(vergence_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS;LOCK" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} vergence_test_support GTest::gtest_main
                        vergence_warnings)
  add_dependencies(${name} vergence)
  set(lock)
  if(T_LOCK)
    set(lock RESOURCE_LOCK ${T_LOCK})
  endif()
  # One label each: gtest_discover_tests flattens a list value into separate arguments.
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "${T_LABELS}" ${lock})
endfunction()

vergence_test(unit_base SOURCES unit/base/clock_test.cpp unit/base/input_file_test.cpp unit/base/output_file_test.cpp unit/base/text_lines_test.cpp LIBS vergence_base)
vergence_test(unit_stereo
  SOURCES unit/stereo/rig_test.cpp unit/stereo/parallax_test.cpp unit/stereo/output_mode_test.cpp
  LIBS vergence_stereo)
vergence_test(unit_runtime
  SOURCES unit/runtime/frame_loop_test.cpp unit/runtime/alpha_test.cpp
          unit/runtime/scene_test.cpp unit/runtime/shapes_test.cpp unit/runtime/stats_test.cpp
          unit/runtime/skinning_test.cpp unit/runtime/morph_test.cpp unit/runtime/effects_test.cpp
  LIBS vergence_runtime)
vergence_test(unit_sims_devices
  SOURCES unit/sims/devices/simulated_tracker_test.cpp unit/sims/devices/simulated_devices_test.cpp
  LIBS vergence_sims_devices)
vergence_test(unit_sims_scenes SOURCES unit/sims/scenes/demo_scenes_test.cpp LIBS vergence_sims_scenes)
vergence_test(unit_application SOURCES unit/application/net_devices_test.cpp unit/application/display_file_test.cpp
  unit/application/cluster_frame_test.cpp
  LIBS vergence_application)
vergence_test(unit_devices
  SOURCES unit/devices/spsc_ring_test.cpp unit/devices/pose_history_test.cpp unit/devices/hub_test.cpp
          unit/devices/hid_descriptor_test.cpp unit/devices/formats_test.cpp unit/devices/device_clock_test.cpp
          unit/devices/hid_decoder_test.cpp unit/devices/hid_drivers_test.cpp unit/devices/imu_filter_test.cpp
          unit/devices/udev_rules_test.cpp unit/devices/xbox360_test.cpp unit/devices/dbc_test.cpp
          unit/devices/can_device_test.cpp unit/devices/hid_recorder_test.cpp unit/devices/hidraw_node_test.cpp
          unit/devices/clock_offset_test.cpp unit/devices/dtrack_test.cpp unit/devices/vrpn_wire_test.cpp
          unit/devices/hub_mirror_test.cpp
  LIBS vergence_sims_devices)
vergence_test(unit_interaction SOURCES unit/interaction/pick_test.cpp unit/interaction/collision_test.cpp
  unit/interaction/pick_behaviors_test.cpp
  LIBS vergence_interaction nlohmann_json::nlohmann_json)
vergence_test(integration_audio SOURCES integration/spatial_sound_test.cpp LIBS vergence_runtime LABELS audio)
vergence_test(integration_render
  SOURCES integration/render_parallax_test.cpp integration/compositor_test.cpp integration/shading_test.cpp
          integration/skinning_render_test.cpp integration/text_render_test.cpp
  LIBS vergence_runtime LABELS render)
# Demo frames checked for what they show (the pick scene's colours at projected positions).
vergence_test(integration_demo_frames SOURCES integration/demo_frames_test.cpp integration/demo_hashes_test.cpp
          integration/single_pass_test.cpp integration/latch_test.cpp
  LIBS vergence_runtime nlohmann_json::nlohmann_json LABELS render)
# Multi-screen displays on one machine (--display): folders per screen, the seam of two walls.
vergence_test(integration_display SOURCES integration/display_test.cpp
  LIBS vergence_application nlohmann_json::nlohmann_json LABELS render)
# Clusters under Open MPI's mpirun on this machine (--oversubscribe): frames against the one-machine
# path for 1, 2 and 4 ranks, failures, a cluster's recording.
find_program(VERGENCE_MPIRUN mpirun REQUIRED)
vergence_test(integration_cluster SOURCES integration/cluster_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS cluster)
target_compile_definitions(integration_cluster PRIVATE VERGENCE_MPIRUN="${VERGENCE_MPIRUN}")
vergence_test(integration_cli
  SOURCES integration/cli_test.cpp integration/rig_cli_test.cpp integration/demo_cli_test.cpp
          integration/hid_decode_cli_test.cpp integration/can_decode_cli_test.cpp
          integration/skin_cli_test.cpp integration/pick_cli_test.cpp
  LIBS vergence_runtime nlohmann_json::nlohmann_json LABELS cli)

add_test(NAME module_includes
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/integration/check_module_includes.cmake)
vergence_test(integration_devices
  SOURCES integration/record_replay_test.cpp integration/candump_peer_test.cpp integration/hid_replay_test.cpp
          integration/replay_render_test.cpp
  LIBS vergence_sims_devices nlohmann_json::nlohmann_json LABELS replay)
vergence_test(integration_session_end SOURCES integration/session_end_test.cpp LIBS nlohmann_json::nlohmann_json LABELS replay)
# One X server at a time: xvfb-run instances started together trip over each other.
vergence_test(integration_window SOURCES integration/window_test.cpp
  LIBS vergence_runtime nlohmann_json::nlohmann_json LABELS window LOCK xvfb)

add_executable(png_compare support/png_compare.cpp)
target_link_libraries(png_compare PRIVATE vergence_runtime vergence_warnings)

add_subdirectory(install)

# The real hidraw path under umockdev: hidapi's hidraw backend against emulated nodes. The
# binary runs under umockdev-wrapper as one ctest entry (gtest discovery would run it
# without the wrapper); run by hand without the wrapper, it skips.
pkg_check_modules(UMOCKDEV REQUIRED IMPORTED_TARGET umockdev-1.0)
find_program(UMOCKDEV_WRAPPER umockdev-wrapper REQUIRED)
add_executable(integration_hidraw integration/hidraw_umockdev_test.cpp)
target_link_libraries(integration_hidraw PRIVATE vergence_devices PkgConfig::UMOCKDEV nlohmann_json::nlohmann_json
                      vergence_test_support
                      GTest::gtest_main vergence_warnings)
add_dependencies(integration_hidraw vergence)
add_test(NAME hidraw_umockdev COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:integration_hidraw>)
set_tests_properties(hidraw_umockdev PROPERTIES LABELS umockdev SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                     ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0:intercept_tls_get_addr=0")
add_subdirectory(fuzz)

# The virtual hardware lane (label kernel): one boot of Debian's kernel under QEMU runs every
# test of lane_tests against real hidraw, uhid, usbfs and vcan nodes. sims/vm/vergence-vm exits
# 77 (a skip, with the reason) where QEMU or the kernel package cannot be had. It runs alone
# (RUN_SERIAL): QEMU emulates on the host's cores, and the CAN load test needs them both.
add_executable(lane_tests lane/lane_test.cpp lane/can_lane_test.cpp)
target_link_libraries(lane_tests PRIVATE vergence_sims_devices vergence_test_support nlohmann_json::nlohmann_json GTest::gtest_main vergence_warnings)
add_dependencies(lane_tests vergence)
add_test(NAME kernel_lane
         COMMAND ${PROJECT_SOURCE_DIR}/sims/vm/vergence-vm --rw ${CMAKE_BINARY_DIR} --timeout 800 --
                 $<TARGET_FILE:lane_tests>)
set_tests_properties(kernel_lane PROPERTIES LABELS kernel SKIP_RETURN_CODE 77 TIMEOUT 900 COST 2000 RUN_SERIAL TRUE)
# The lane from a checkout anywhere: vergence-vm copied under /tmp (a space and a comma in the path).
add_test(NAME kernel_lane_paths COMMAND ${PROJECT_SOURCE_DIR}/tests/lane/vm_paths.sh)
set_tests_properties(kernel_lane_paths PROPERTIES LABELS kernel SKIP_RETURN_CODE 77 TIMEOUT 400 RUN_SERIAL TRUE)

# OpenXR: the test runtime (tests/support/xr_test_runtime.cpp), loaded by the real Khronos
# loader through the manifest below (XR_RUNTIME_JSON), and the tests that run Vergence against it
# with Khronos' core validation layer on.
add_library(vergence_xr_test_runtime MODULE support/xr_test_runtime.cpp)
target_link_libraries(vergence_xr_test_runtime PRIVATE OpenXR::headers nlohmann_json::nlohmann_json vergence_warnings)
set_target_properties(vergence_xr_test_runtime PROPERTIES CXX_VISIBILITY_PRESET hidden)
set(VERGENCE_XR_TEST_RUNTIME_JSON ${CMAKE_CURRENT_BINARY_DIR}/xr/vergence_test_runtime.json)
file(GENERATE OUTPUT ${VERGENCE_XR_TEST_RUNTIME_JSON}
     CONTENT "{\"file_format_version\": \"1.0.0\", \"runtime\": {\"name\": \"Vergence test runtime\", \"library_path\": \"$<TARGET_FILE:vergence_xr_test_runtime>\"}}\n")
vergence_test(integration_xr SOURCES integration/xr_info_test.cpp integration/xr_session_test.cpp
          integration/xr_display_test.cpp integration/xr_input_test.cpp integration/xr_run_test.cpp
  LIBS vergence_runtime nlohmann_json::nlohmann_json LABELS xr)
target_compile_definitions(integration_xr PRIVATE VERGENCE_XR_TEST_RUNTIME_JSON="${VERGENCE_XR_TEST_RUNTIME_JSON}")
add_dependencies(integration_xr vergence_xr_test_runtime)
# The window tests run a headset's mirror against it too.
target_compile_definitions(integration_window PRIVATE VERGENCE_XR_TEST_RUNTIME_JSON="${VERGENCE_XR_TEST_RUNTIME_JSON}")
add_dependencies(integration_window vergence_xr_test_runtime)

# Network tracker peers (label net): a VRPN server and an ART DTrack sender written from the
# protocol facts (shared/protocols/VRPN.md, ART's DTrack2 output format), never from
# devices/net's clients; as a library for in-process tests and as programs for CLI tests,
# whose paths other tests get as VERGENCE_VRPN_TEST_SERVER and VERGENCE_DTRACK_TEST_SENDER.
add_library(vergence_net_peers STATIC support/vrpn_peer.cpp support/dtrack_sender.cpp support/peer_cli.cpp)
target_include_directories(vergence_net_peers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vergence_net_peers PUBLIC vergence_base PRIVATE vergence_warnings)
add_executable(vrpn_test_server support/vrpn_test_server.cpp)
target_link_libraries(vrpn_test_server PRIVATE vergence_net_peers vergence_warnings)
add_executable(dtrack_test_sender support/dtrack_test_sender.cpp)
target_link_libraries(dtrack_test_sender PRIVATE vergence_net_peers vergence_warnings)
set(VERGENCE_NET_PEER_DEFINITIONS VERGENCE_VRPN_TEST_SERVER="$<TARGET_FILE:vrpn_test_server>"
    VERGENCE_DTRACK_TEST_SENDER="$<TARGET_FILE:dtrack_test_sender>")
vergence_test(integration_net_peers SOURCES integration/net_peers_test.cpp LIBS vergence_net_peers LABELS net)
target_compile_definitions(integration_net_peers PRIVATE ${VERGENCE_NET_PEER_DEFINITIONS})
add_dependencies(integration_net_peers vrpn_test_server dtrack_test_sender)
# Vergence against the peers: network trackers through the CLI.
vergence_test(integration_net SOURCES integration/net_tracker_test.cpp LABELS net)
target_compile_definitions(integration_net PRIVATE ${VERGENCE_NET_PEER_DEFINITIONS})
add_dependencies(integration_net vrpn_test_server dtrack_test_sender)

# After the test runtime: the XR benchmark runs against it.
add_subdirectory(bench)
