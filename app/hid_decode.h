// `vergence hid-decode`: what a HID report descriptor says, for people and for programs.
#pragma once

#include <optional>
#include <string>

namespace vergence::app {

struct HidDecodeOptions {
    std::string source;  // a file (binary, hex or hid-recorder), "-" for stdin, or /dev/hidrawN
    bool json = false;
    bool events = false; // decode the recording's E: lines too (or a hidraw node's reports as they come)
    std::optional<int> device;  // which D: device of a recording with several (only for recordings)
};

int run_hid_decode(const HidDecodeOptions& o);

}  // namespace vergence::app
