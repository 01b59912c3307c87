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
  ${PROJECT_SOURCE_DIR}/devices/record/text_lines.cpp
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

if(fuzz_ok)
  set(fuzz_hid ${CMAKE_CURRENT_BINARY_DIR}/fuzz_hid)
  add_custom_command(
    OUTPUT ${fuzz_hid}
    COMMAND ${VERGENCE_CLANGXX} -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${PROJECT_SOURCE_DIR} ${fuzz_hid_sources} -o ${fuzz_hid}
    DEPENDS ${fuzz_hid_sources}
    COMMENT "Building the HID fuzz target with clang (libFuzzer)"
    VERBATIM)
  add_custom_target(fuzz_targets ALL DEPENDS ${fuzz_hid})
  # New inputs go to the first folder (in the build tree); the seeds are the HID corpus.
  set(fuzz_work ${CMAKE_CURRENT_BINARY_DIR}/fuzz_hid_corpus)
  add_test(NAME fuzz_hid
           COMMAND sh -c "mkdir -p '${fuzz_work}' && exec '${fuzz_hid}' -max_total_time=${fuzz_seconds} -seed=1 -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 -artifact_prefix='${fuzz_work}/' '${fuzz_work}' '${PROJECT_SOURCE_DIR}/tests/data/hid' '${PROJECT_SOURCE_DIR}/tests/fuzz/seeds'")
else()
  add_test(NAME fuzz_hid
           COMMAND sh -c "echo 'skipped: clang++ with libFuzzer (Debian: clang, libclang-rt-14-dev) was not found'; exit 77")
  set_tests_properties(fuzz_hid PROPERTIES SKIP_RETURN_CODE 77)
endif()
# A small quarantine keeps ASan reusing memory: fresh pages (faults) cost more than the work.
set_tests_properties(fuzz_hid PROPERTIES LABELS fuzz TIMEOUT 300 COST 1000
                     ENVIRONMENT "ASAN_OPTIONS=quarantine_size_mb=8:malloc_context_size=4")
