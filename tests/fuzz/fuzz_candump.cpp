// libFuzzer target for candump logs: the reader, and for every frame it accepts, the frame
// written back in candump's notation (lib.c's sprint_canframe) must read back as the same
// frame and write back the same text (else abort). Error frames are described too. Seeded
// with examples/can/drive.log and tests/fuzz/seeds (candump_forms.log: every form lib.c's
// parse_canframe reads; candump_read_past.log: what it reads by reading past a part, and one
// it refuses; candump_cut.log: a last line cut short). Read both as a session's stream and
// as another tool's log.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "devices/can_transport.h"
#include "devices/record/candump.h"

using namespace vergence::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    (void)record::parse_candump(text, "fuzz.log", /*recorded=*/true);
    auto log = record::parse_candump(text, "fuzz.log");
    if (!log) return 0;
    for (const record::CanLogEntry& e : log->entries) {
        const std::string again = record::format_can_frame(e.frame);
        auto back = record::parse_can_frame(again);
        if (!back || !(*back == e.frame) || record::format_can_frame(*back) != again) std::abort();
        if (e.frame.error) (void)describe_error_frame(e.frame);
    }
    return 0;
}
