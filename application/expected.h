// Per-frame outputs of a run, for replay tests: the head pose latched at each frame's
// display time, the controllers' channel values and the frame's hash. `replay
// --write-expected` writes them, `replay --check` compares a run against them and reports
// the first difference (docs/FORMATS.md).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/result.h"
#include "base/time.h"

namespace vergence::application {

struct FrameOutput {
    std::int64_t index = 0;
    Time display_time = 0;  // ns since the run's start
    glm::dvec3 head_position{0.0};
    glm::dquat head_orientation{1, 0, 0, 0};
    std::string head_origin;  // exact, interpolated, predicted, invalid
    std::map<std::string, double> channels;  // "<device>/<channel>" -> value
    std::uint64_t hash = 0;
};

// Writes beside PATH.part and renames it into place.
Status write_expected(const std::string& path, const std::vector<FrameOutput>& frames);
// Whether write_expected can write PATH, checked before a run: not a directory or another
// kind of file (PATH.part neither), in a folder that exists and may be written. A stale
// PATH.part (a killed run's) is no obstacle: write_expected writes over it.
Status check_expected_output(const std::string& path);
// Reads and checks an expected file: a regular file, nesting, then every field's type and
// range (finite numbers, 16 hex digits of hash, frames in order); errors name the file and
// the frame.
Result<std::vector<FrameOutput>> read_expected(const std::string& path);
// A sentence naming the first difference, or nothing when they agree exactly.
std::optional<std::string> first_difference(const std::vector<FrameOutput>& expected,
                                            const std::vector<FrameOutput>& actual);

}  // namespace vergence::application
