// libFuzzer target for the hub mirror's wire format (devices/mirror/hub_mirror.h): an input is
// one frame's bytes. A decode either fails with an error that names its byte offset, or gives
// a delta within the format's limits (at most 4096 channels, gamepad controls on channels the
// device has) whose encoding decodes again and encodes to the same bytes, never longer than
// the input (else abort). Seeded with encodings of a few deltas (tests/fuzz/seeds_hub_delta,
// written by the unit test HubDelta.TheFuzzSeedsAreEncodingsOfTheseDeltas).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "devices/mirror/hub_mirror.h"

using namespace vergence::devices;
using namespace vergence::devices::mirror;

namespace {

void check_limits(const HubDelta& d) {
    for (const MirroredDevice& m : d.added) {
        if (m.channels.size() > 4096) std::abort();
        const auto on_a_channel = [&](const GamepadLayout::Source& s) {
            return s.channel == -1 || (s.channel >= 0 && static_cast<std::size_t>(s.channel) < m.channels.size());
        };
        for (std::size_t i = 0; i < kGamepadButtons; ++i)
            if (!on_a_channel(m.gamepad.button(static_cast<GamepadButton>(i)))) std::abort();
        for (std::size_t i = 0; i < kGamepadAxes; ++i)
            if (!on_a_channel(m.gamepad.axis(static_cast<GamepadAxis>(i)))) std::abort();
    }
    for (const auto& [h, s] : d.samples)
        if (s.raw.size > kMaxRawBytes || static_cast<int>(s.kind) > static_cast<int>(ChannelKind::raw)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto d = decode(std::span(data, size));
    if (!d) {
        if (d.error().message.rfind("hub delta: byte ", 0) != 0) std::abort();
        return 0;
    }
    check_limits(d.value());
    std::vector<std::uint8_t> once;
    encode(d.value(), once);
    if (once.size() > size) std::abort();
    const auto again = decode(once);
    if (!again) std::abort();
    std::vector<std::uint8_t> twice;
    encode(again.value(), twice);
    if (twice != once) std::abort();
    return 0;
}
