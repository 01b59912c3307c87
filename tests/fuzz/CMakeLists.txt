# libFuzzer targets, built with Debian's clang beside the g++ build (the project's own
# compiler flags do not apply: libFuzzer needs clang's -fsanitize=fuzzer). ctest runs each for
# a bounded time, label fuzz; without clang++ and its fuzzer runtime the test skips.
find_program(VERGENCE_CLANGXX NAMES clang++ clang++-14)
set(fuzz_seconds 20 CACHE STRING "How long the suite runs each fuzz target")

set(fuzz_hid_sources
  ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_hid.cpp
  ${PROJECT_SOURCE_DIR}/devices/hid/report_descriptor.cpp
  ${PROJECT_SOURCE_DIR}/devices/hid/report_fields.cpp
  ${PROJECT_SOURCE_DIR}/devices/hid/report_decoder.cpp
  ${PROJECT_SOURCE_DIR}/devices/hid/descriptor_text.cpp
  ${PROJECT_SOURCE_DIR}/devices/hid/descriptor_file.cpp
  ${PROJECT_SOURCE_DIR}/devices/hid/usages.cpp
  ${PROJECT_SOURCE_DIR}/base/text_lines.cpp ${PROJECT_SOURCE_DIR}/base/input_file.cpp
  ${PROJECT_SOURCE_DIR}/devices/record/hid_recorder.cpp)

set(fuzz_probe ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp)
file(WRITE ${fuzz_probe} "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
set(fuzz_ok FALSE)
if(VERGENCE_CLANGXX)
  execute_process(COMMAND ${VERGENCE_CLANGXX} -fsanitize=fuzzer ${fuzz_probe} -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
                  RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(fuzz_ok TRUE)
  endif()
endif()

# vergence_fuzz(<name> SOURCES ... CORPUS dir... [MAX_LEN n]): a clang libFuzzer binary run for
# fuzz_seconds by ctest (label fuzz), new inputs kept in the build tree, seeded with CORPUS.
function(vergence_fuzz name)
  cmake_parse_arguments(F "" "MAX_LEN" "SOURCES;CORPUS;LINK" ${ARGN})
  if(NOT F_MAX_LEN)
    set(F_MAX_LEN 4096)
  endif()
  if(fuzz_ok)
    set(bin ${CMAKE_CURRENT_BINARY_DIR}/${name})
    add_custom_command(
      OUTPUT ${bin}
      COMMAND ${VERGENCE_CLANGXX} -std=c++20 -O1 -g -fno-omit-frame-pointer
              -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
              -I${PROJECT_SOURCE_DIR} ${F_SOURCES} ${F_LINK} -o ${bin}
      DEPENDS ${F_SOURCES}
      COMMENT "Building the ${name} fuzz target with clang (libFuzzer)"
      VERBATIM)
    add_custom_target(${name}_target ALL DEPENDS ${bin})
    set(work ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
    set(corpus)
    foreach(dir ${F_CORPUS})
      string(APPEND corpus " '${dir}'")
    endforeach()
    add_test(NAME ${name}
             COMMAND sh -c "mkdir -p '${work}' && exec '${bin}' -max_total_time=${fuzz_seconds} -seed=1 -timeout=10 -rss_limit_mb=2048 -max_len=${F_MAX_LEN} -print_final_stats=1 -artifact_prefix='${work}/' '${work}'${corpus}")
  else()
    add_test(NAME ${name}
             COMMAND sh -c "echo 'skipped: clang++ with libFuzzer (Debian: clang, libclang-rt-14-dev) was not found'; exit 77")
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  # A small quarantine keeps ASan reusing memory: fresh pages (faults) cost more than the work.
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 300 COST 1000
                       ENVIRONMENT "ASAN_OPTIONS=quarantine_size_mb=8:malloc_context_size=4")
endfunction()

vergence_fuzz(fuzz_hid SOURCES ${fuzz_hid_sources}
              CORPUS ${PROJECT_SOURCE_DIR}/tests/data/hid ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds)
vergence_fuzz(fuzz_dbc
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_dbc.cpp ${PROJECT_SOURCE_DIR}/devices/can/dbc.cpp
          ${PROJECT_SOURCE_DIR}/devices/can/dbc_codec.cpp ${PROJECT_SOURCE_DIR}/devices/can_transport.cpp
          ${PROJECT_SOURCE_DIR}/base/text_lines.cpp ${PROJECT_SOURCE_DIR}/base/input_file.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/data/can ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_dbc
  MAX_LEN 16384)
vergence_fuzz(fuzz_candump
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_candump.cpp ${PROJECT_SOURCE_DIR}/devices/record/candump.cpp
          ${PROJECT_SOURCE_DIR}/devices/can_transport.cpp ${PROJECT_SOURCE_DIR}/base/text_lines.cpp ${PROJECT_SOURCE_DIR}/base/input_file.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds)
vergence_fuzz(fuzz_can_device
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_can_device.cpp ${PROJECT_SOURCE_DIR}/devices/can/can_description.cpp
          ${PROJECT_SOURCE_DIR}/devices/can/can_device.cpp
          ${PROJECT_SOURCE_DIR}/devices/device.cpp ${PROJECT_SOURCE_DIR}/devices/gamepad.cpp ${PROJECT_SOURCE_DIR}/devices/can/socketcan.cpp
          ${PROJECT_SOURCE_DIR}/devices/can/dbc.cpp ${PROJECT_SOURCE_DIR}/devices/can/dbc_codec.cpp
          ${PROJECT_SOURCE_DIR}/devices/can_transport.cpp ${PROJECT_SOURCE_DIR}/base/text_lines.cpp
          ${PROJECT_SOURCE_DIR}/base/input_file.cpp ${PROJECT_SOURCE_DIR}/base/json_nesting.cpp ${PROJECT_SOURCE_DIR}/base/clock.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_can_device
  MAX_LEN 16384)
# The glTF path links Debian's tinygltf (a shared library: its own code is not instrumented).
vergence_fuzz(fuzz_gltf
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_gltf.cpp ${PROJECT_SOURCE_DIR}/runtime/gltf/gltf_model.cpp
          ${PROJECT_SOURCE_DIR}/runtime/gltf/gltf_json_check.cpp ${PROJECT_SOURCE_DIR}/runtime/gltf/gltf_pose.cpp
          ${PROJECT_SOURCE_DIR}/runtime/dynamic/skinning.cpp
          ${PROJECT_SOURCE_DIR}/base/input_file.cpp ${PROJECT_SOURCE_DIR}/base/json_nesting.cpp
  LINK -ltinygltf
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_gltf
  MAX_LEN 65536)
vergence_fuzz(fuzz_tum
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_tum.cpp ${PROJECT_SOURCE_DIR}/devices/record/tum.cpp
          ${PROJECT_SOURCE_DIR}/base/text_lines.cpp ${PROJECT_SOURCE_DIR}/base/input_file.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_text)
vergence_fuzz(fuzz_dtrack
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_dtrack.cpp ${PROJECT_SOURCE_DIR}/devices/net/dtrack.cpp
          ${PROJECT_SOURCE_DIR}/devices/net/clock_offset.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_dtrack
  MAX_LEN 8192)
vergence_fuzz(fuzz_script
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_script.cpp ${PROJECT_SOURCE_DIR}/sims/devices/simulated_controller.cpp
          ${PROJECT_SOURCE_DIR}/sims/devices/simulated_hid.cpp ${PROJECT_SOURCE_DIR}/devices/hid/report_descriptor.cpp
          ${PROJECT_SOURCE_DIR}/devices/hid/report_fields.cpp ${PROJECT_SOURCE_DIR}/base/input_file.cpp
          ${PROJECT_SOURCE_DIR}/base/text_lines.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_text)
vergence_fuzz(fuzz_options
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_options.cpp ${PROJECT_SOURCE_DIR}/application/options.cpp
          ${PROJECT_SOURCE_DIR}/stereo/output_mode.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_options
  MAX_LEN 256)
vergence_fuzz(fuzz_xr_frames
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_xr_frames.cpp ${PROJECT_SOURCE_DIR}/application/xr_frames.cpp
          ${PROJECT_SOURCE_DIR}/devices/record/tum.cpp ${PROJECT_SOURCE_DIR}/base/text_lines.cpp
          ${PROJECT_SOURCE_DIR}/base/input_file.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_xr)
vergence_fuzz(fuzz_vrpn
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_vrpn.cpp ${PROJECT_SOURCE_DIR}/devices/net/vrpn_wire.cpp
          ${PROJECT_SOURCE_DIR}/devices/net/clock_offset.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_vrpn
  MAX_LEN 8192)
vergence_fuzz(fuzz_hub_delta
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_hub_delta.cpp ${PROJECT_SOURCE_DIR}/devices/mirror/hub_delta.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_hub_delta
  MAX_LEN 16384)
vergence_fuzz(fuzz_cluster_frame
  SOURCES ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_cluster_frame.cpp ${PROJECT_SOURCE_DIR}/application/cluster_frame.cpp
          ${PROJECT_SOURCE_DIR}/devices/mirror/hub_delta.cpp
  CORPUS ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds_cluster_frame
  MAX_LEN 16384)
