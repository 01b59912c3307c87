// `vergence can-decode`: CAN frames from a candump log or a live interface, decoded through a
// DBC the way `cantools decode` does, as text or as one JSON object per frame.
#pragma once

#include <string>

namespace vergence::app {

struct CanDecodeOptions {
    std::string dbc;    // optional: without it, the frames only
    std::string log;    // a candump -l log, "-" for standard input
    std::string iface;  // or a live SocketCAN interface
    bool json = false;
    long long count = -1;  // live: stop after this many frames (-1: until interrupted)
};

int run_can_decode(const CanDecodeOptions& o);

}  // namespace vergence::app
