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
#include "base/text_lines.h"
#include "devices/pose.h"

namespace vergence::devices::record {

struct TumTrajectory {
    std::string origin;  // the file, for messages
    std::vector<PoseSample> poses;  // time = seconds since the start, as nanoseconds
    std::vector<int> lines;  // each pose's line in the file
    bool has_velocities = false;  // a sidecar was read
    std::vector<std::string> warnings;
};

// A last line that does not parse is dropped with a warning (a recording cut short). One
// that parses is kept, as evo and the TUM tools read it, with a warning that it may be cut,
// unless `recorded`: a recorded stream ends every record with a newline, so a last line
// without one was cut short even when what is left of it parses, and it is dropped.
Result<TumTrajectory> parse_tum(std::string_view text, const std::string& origin, bool recorded = false);
// Adds the sidecar's velocities and validity: one line per pose, at the pose's time, in
// order (a recorded stream, so a last line without a newline is dropped with a warning).
// Any other disagreement is an error naming both files' lines, except that a recording
// `cut_short` (killed between a pose and its velocity) may miss the last pose's line: that
// pose is then dropped with a warning.
Status parse_tum_velocities(std::string_view text, const std::string& origin, TumTrajectory& into,
                            bool cut_short = false);
// With a sidecar the pair is read as a recorded stream.
Result<TumTrajectory> read_tum(const std::string& path, const std::optional<std::string>& velocity_path,
                               bool cut_short = false);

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
