// Poses in the TUM RGB-D benchmark's trajectory format (read by trajectory evaluation
// tools such as evo): one line per pose, "t tx ty tz qx qy qz qw", t in seconds. TUM has no
// velocities, so they go to a sidecar file in the same style (docs/FORMATS.md):
// "t vx vy vz wx wy wz validity" with the angular velocity in the body frame and the
// validity bits of devices/pose.h. Numbers are written so that they read back exactly.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "base/result.h"
#include "devices/pose.h"
#include "devices/record/text_lines.h"

namespace vergence::devices::record {

struct TumTrajectory {
    std::vector<PoseSample> poses;      // time = seconds since the start, as nanoseconds
    bool has_velocities = false;        // a sidecar was read
    std::vector<std::string> warnings;
};

Result<TumTrajectory> parse_tum(std::string_view text, const std::string& origin);
// Adds the sidecar's velocities and validity to poses at the same times.
Status parse_tum_velocities(std::string_view text, const std::string& origin, TumTrajectory& into);
Result<TumTrajectory> read_tum(const std::string& path, const std::optional<std::string>& velocity_path);

class TumWriter {
public:
    // velocity_path: where the sidecar goes; empty for none.
    static Result<TumWriter> create(const std::string& path, const std::string& velocity_path);
    Status write(Duration since_start, const Pose& pose);

private:
    TumWriter(LineWriter p, std::optional<LineWriter> v) : poses_(std::move(p)), velocities_(std::move(v)) {}
    LineWriter poses_;
    std::optional<LineWriter> velocities_;
};

// Seconds with nine decimals: an exact nanosecond count.
std::string format_seconds(Duration t);
bool parse_seconds(std::string_view s, Duration& out);

}  // namespace vergence::devices::record
