// Per-frame outputs of a run, for replay tests: the head pose latched at each frame's
// display time, the controllers' channel values and the frame's hash (0 for a frame not
// drawn: --no-render, --render-every), and the eye size the hashes were drawn at. `replay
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
#include "stereo/output_mode.h"

namespace vergence::application {

struct FrameOutput {
    std::int64_t index = 0;
    Time display_time = 0;  // ns since the run's start
    glm::dvec3 head_position{0.0};
    glm::dquat head_orientation{1, 0, 0, 0};
    std::string head_origin;  // exact, interpolated, predicted, invalid
    std::map<std::string, double> channels;  // "<device>/<channel>" -> value
    std::uint64_t hash = 0;  // 0: the frame was not drawn
};

struct ExpectedOutputs {
    // Each eye image's size the hashes were drawn at; none when nothing was drawn
    // (--no-render), or in a file written before the size was kept.
    std::optional<stereo::Extent> eye_size;
    std::vector<FrameOutput> frames;
};

// Writes beside PATH.part and renames it into place; `eye_size`: the size the frames were
// drawn at (none: nothing was drawn).
Status write_expected(const std::string& path, const std::vector<FrameOutput>& frames,
                      std::optional<stereo::Extent> eye_size);
// Whether write_expected can write PATH, checked before a run: not a directory or another
// kind of file (PATH.part neither), in a folder that exists and may be written. A stale
// PATH.part (a killed run's) is no obstacle: write_expected writes over it.
Status check_expected_output(const std::string& path);
// Reads and checks an expected file: a regular file, nesting, then every field's type and
// range (finite numbers, 16 hex digits of hash, frames in order, a size of two whole
// numbers); errors name the file and the frame.
Result<ExpectedOutputs> read_expected(const std::string& path);
// Whether a run drawing eye images of `eye_size` can compare frame hashes with the file at
// `path` (read as `expected`): hashes compare only at the size they were drawn at, so
// another size is refused, with the size to replay at.
Status check_expected_size(const std::string& path, const ExpectedOutputs& expected, stereo::Extent eye_size);
// A sentence naming the first difference, or nothing when they agree exactly. Frame hashes
// are compared where both hashes are drawn ones (not 0), everything else at every frame;
// `hash_note` is added to a hash difference's sentence.
std::optional<std::string> first_difference(const std::vector<FrameOutput>& expected,
                                            const std::vector<FrameOutput>& actual, const std::string& hash_note = {});
// How many frames' hashes first_difference compares: those both runs drew.
std::size_t hashes_compared(const std::vector<FrameOutput>& expected, const std::vector<FrameOutput>& actual);

}  // namespace vergence::application
