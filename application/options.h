// The parsers of what the vergence commands take: numbers, sizes, modes and composite values.
// Every parser returns an Error whose message names the flag and the value, in one line.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "base/result.h"
#include "stereo/output_mode.h"

namespace vergence::application {

// The screen a demo and `vergence rig` assume: W, H, D metres (0.6 m wide, 0.65 m away).
inline constexpr std::array<double, 3> kDefaultScreen = {0.60, 0.3375, 0.65};

// ---- numbers typed on the command line ----
// Every numeric flag goes through parse_number or parse_whole_number: the text must be a
// finite number inside the flag's range, and an error repeats the flag and the text and says
// what is expected ("--rate 1e-10: out of range; expected 1 to 1000 Hz"). A negative count is
// an error, never a huge unsigned value.

// The values a flag (or one component of it) accepts: min to max, min itself refused when
// `above_min`.
struct NumberRange {
    double min = 0, max = 0;
    const char* unit = "";  // said after the range: "Hz", "mm", "m", "s"
    bool above_min = false;  // (min, max] instead of [min, max]
};

Result<double> parse_number(const std::string& flag, const std::string& typed, const NumberRange& range);
// Digits with an optional '-' (no fraction, exponent or hex), from min to max.
Result<std::int64_t> parse_whole_number(const std::string& flag, const std::string& typed, std::int64_t min,
                                        std::int64_t max);

// One component of a comma-separated value: its name for messages and its range.
struct NumberComponent {
    const char* name;
    NumberRange range;
};
// N comma-separated numbers, each in its component's range: "0.6,0.34,0.65".
template <std::size_t N>
Result<std::array<double, N>> parse_numbers(const std::string& flag, const std::string& text,
                                            const std::array<NumberComponent, N>& components);
// The same with any finite number in each component.
template <std::size_t N>
Result<std::array<double, N>> parse_numbers(const std::string& flag, const std::string& text);

// A screen or head geometry in metres: sizes and distances from 1 mm to 1 km.
inline constexpr NumberRange kLengthRange{0.001, 1000, "m"};

// Lengths, distances and times more than one command's flags accept.
inline constexpr NumberRange kIpdRange{0, 200, "mm"};
inline constexpr NumberRange kConvergenceRange{0.01, 10000, "m"};
inline constexpr NumberRange kScreenSideRange{0.01, 100, "m"};
inline constexpr std::array<NumberComponent, 3> kScreenComponents{
    {{"W", kScreenSideRange}, {"H", kScreenSideRange}, {"D", kScreenSideRange}}};
// Seconds into a scene or clip, either way of 0 (before a clip's first key is its first pose):
// what a nanosecond Time holds.
inline constexpr NumberRange kTimeRange{-9.2e9, 9.2e9, "s"};

// Frames a run may have: a run with an output folder keeps each frame's record until the end
// for stats.json (a few hundred bytes; a 20,000-frame --no-render run peaks at 29 MB), a
// replay with --write-expected or --check each frame's outputs too, so a counted run is
// bounded; 1,000,000 frames is over 3 hours at 90 Hz. A window without --out keeps only
// the summary's bounded share (FrameSummary) and may run until closed (--frames 0).
inline constexpr std::int64_t kMaxFrames = 1'000'000;
// The frames of `duration_s` at `rate_hz` (rounded up), or an error naming `what` (the flag
// and the text typed, or the file the duration came from) when that is not 1..kMaxFrames.
Result<std::int64_t> frames_for_duration(const std::string& what, double duration_s, double rate_hz);

// "960x540": each side 16..8192 pixels.
Result<stereo::Extent> parse_size(const std::string& flag, const std::string& text);
Result<stereo::OutputMode> parse_mode(const std::string& text);

// The one-line error every command prints for bad input ("<program>: error: ..."); returns
// the exit status 2.
int fail(const std::string& message);
// The program that speaks in errors and warnings: "vergence", or an application's name
// (vergence::run sets it).
const char* program_name();
void set_program_name(std::string name);

}  // namespace vergence::application
