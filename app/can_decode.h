// `vergence can-decode`: CAN frames from a candump log or a live interface, decoded through a
// DBC the way `cantools decode` does, as text or as one JSON object per frame.
#pragma once

#include <optional>
#include <string>

namespace vergence::app {

// The paths and interface as typed (absent when not given), checked by run_can_decode: an
// empty one is an error.
struct CanDecodeOptions {
    std::optional<std::string> dbc;    // optional: without it, the frames only
    std::optional<std::string> log;    // a candump -l log, "-" for standard input (the default)
    std::optional<std::string> iface;  // or a live SocketCAN interface
    bool json = false;
    long long count = -1;  // stop after this many frames (-1: the whole log; live, until interrupted)
};

int run_can_decode(const CanDecodeOptions& o);

}  // namespace vergence::app
