// A recorded session: a folder with session.json (docs/FORMATS.md) naming the devices, their
// stream files, the clock base and the software version, beside one stream file per device
// in its field's format (.hid hid-recorder, .tum TUM poses + .velocity, .log candump, .usb).
#pragma once

#include <string>
#include <vector>

#include "base/result.h"
#include "devices/device.h"

namespace vergence::devices::record {

inline constexpr int kSessionVersion = 1;
// The longest session: stream times are nanoseconds in 64 bits (the TUM and candump readers'
// limit too).
inline constexpr double kMaxSessionSeconds = 9e9;

struct SessionDevice {
    std::string id;  // unique in the session: "head", "controller"
    std::string stream;  // file name in the session folder
    std::string velocities;  // pose streams: the velocity sidecar's file name, or empty
    std::string interface;  // CAN: the interface name
    DeviceDescriptor descriptor;  // path, name, serial, role, transport, ids as recorded
};

struct Session {
    int version = kSessionVersion;
    std::string software;  // "vergence 0.1.0"
    Time clock_base_ns = 0;  // the timeline time that stream times count from
    double duration_s = 0;  // 0 while recording: to the last frame's display time
    std::int64_t frames = 0;  // frames the run ran (fewer than its command's when stopped); 0 while recording
    std::vector<std::string> demo;  // the demo command the recording ran ("demo", "helicopter", ...)
    std::vector<SessionDevice> devices;

    // Whether the recording wrote its end; a session killed (SIGKILL, a crash) did not, and
    // its streams say where it ended.
    bool finished() const { return duration_s > 0 || frames > 0; }
};

// Reads DIR/session.json and checks it before use: nesting (base/json_nesting.h), every
// field's type and range, known kinds, unique ids, stream files present. Errors name the
// file, and the device and field.
Result<Session> read_session(const std::string& dir);
// Writes DIR/session.json beside a temporary file and renames it into place.
Status write_session(const std::string& dir, const Session& s);

}  // namespace vergence::devices::record
