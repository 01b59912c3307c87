#include "application/options.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace vergence::application {
namespace {

// "%g" without a trailing exponent surprise for whole values: 1000, not 1e+03.
std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, std::abs(v) >= 1e-3 && std::abs(v) < 1e15 ? "%.15g" : "%g", v);
    return buf;
}

std::string expected_text(const NumberRange& r) {
    if (r.min == -std::numeric_limits<double>::max() && r.max == std::numeric_limits<double>::max())
        return "a finite number";
    std::string s = r.above_min ? "more than " + number_text(r.min) + " and at most " + number_text(r.max)
                                : number_text(r.min) + " to " + number_text(r.max);
    if (*r.unit) s += std::string(" ") + r.unit;
    return s;
}

// What is wrong with `text` as a number in `r`; empty when nothing is.
std::string number_problem(std::string_view text, const NumberRange& r, double& out) {
    const char* end = text.data() + text.size();
    auto [p, ec] = std::from_chars(text.data(), end, out);
    if (text.empty() || p != end || (ec != std::errc() && ec != std::errc::result_out_of_range)) return "not a number";
    if (std::isnan(out)) return "not a number";
    if (ec == std::errc::result_out_of_range || std::isinf(out)) return "out of range";
    if (out < r.min || out > r.max || (r.above_min && out == r.min)) return "out of range";
    return {};
}

}  // namespace

namespace {
std::string& program() {
    static std::string name = "vergence";
    return name;
}
}  // namespace

const char* program_name() { return program().c_str(); }
void set_program_name(std::string name) { program() = std::move(name); }

int fail(const std::string& message) {
    // One line, whatever was typed: a line break or other control character inside a value
    // (a flag's text, a file name) is written as \n, \r or \xNN; a tab stays.
    std::string line;
    for (const char c : message) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\n') line += "\\n";
        else if (c == '\r') line += "\\r";
        else if ((u < 0x20 && c != '\t') || u == 0x7f) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", u);
            line += hex;
        } else {
            line += c;
        }
    }
    std::fprintf(stderr, "%s: error: %s\n", program_name(), line.c_str());
    return 2;
}

Result<double> parse_number(const std::string& flag, const std::string& typed, const NumberRange& range) {
    double v = 0;
    if (const std::string problem = number_problem(typed, range, v); !problem.empty())
        return Error{flag + " " + typed + ": " + problem + "; expected " + expected_text(range)};
    return v;
}

Result<std::int64_t> parse_whole_number(const std::string& flag, const std::string& typed, std::int64_t min,
                                        std::int64_t max) {
    const std::string expected = "; expected a whole number from " + std::to_string(min) + " to " + std::to_string(max);
    std::int64_t v = 0;
    const char* end = typed.data() + typed.size();
    auto [p, ec] = std::from_chars(typed.data(), end, v);
    if (typed.empty() || p != end || (ec != std::errc() && ec != std::errc::result_out_of_range))
        return Error{flag + " " + typed + ": not a whole number" + expected};
    if (ec == std::errc::result_out_of_range || v < min || v > max)
        return Error{flag + " " + typed + ": out of range" + expected};
    return v;
}

template <std::size_t N>
Result<std::array<double, N>> parse_numbers(const std::string& flag, const std::string& text,
                                            const std::array<NumberComponent, N>& components) {
    std::string names;
    for (const auto& c : components) names += (names.empty() ? "" : ",") + std::string(c.name);
    std::array<double, N> out{};
    std::size_t start = 0;
    for (std::size_t i = 0; i < N; ++i) {
        const std::size_t comma = i + 1 < N ? text.find(',', start) : text.size();
        if (comma == std::string::npos || (i + 1 == N && text.find(',', start) != std::string::npos))
            return Error{flag + " " + text + ": expected " + std::to_string(N) + " comma-separated numbers " + names};
        const std::string_view part = std::string_view(text).substr(start, comma - start);
        if (const std::string problem = number_problem(part, components[i].range, out[i]); !problem.empty())
            return Error{flag + " " + text + ": " + components[i].name + " " + std::string(part) + " is " + problem +
                         "; expected " + expected_text(components[i].range)};
        start = comma + 1;
    }
    return out;
}

template <std::size_t N>
Result<std::array<double, N>> parse_numbers(const std::string& flag, const std::string& text) {
    std::array<NumberComponent, N> components;
    static const char* const kNames[] = {"1st", "2nd", "3rd", "4th", "5th", "6th"};
    static_assert(N <= std::size(kNames));
    constexpr double kMax = std::numeric_limits<double>::max();
    for (std::size_t i = 0; i < N; ++i) components[i] = {kNames[i], {-kMax, kMax}};
    return parse_numbers<N>(flag, text, components);
}

#define VERGENCE_PARSE_NUMBERS(N)                                                                   \
    template Result<std::array<double, N>> parse_numbers<N>(const std::string&, const std::string&, \
                                                            const std::array<NumberComponent, N>&); \
    template Result<std::array<double, N>> parse_numbers<N>(const std::string&, const std::string&);
VERGENCE_PARSE_NUMBERS(3)
VERGENCE_PARSE_NUMBERS(4)
VERGENCE_PARSE_NUMBERS(6)
#undef VERGENCE_PARSE_NUMBERS
// --tracker-transform: seven named components.
template Result<std::array<double, 7>> parse_numbers<7>(const std::string&, const std::string&,
                                                        const std::array<NumberComponent, 7>&);

Result<std::int64_t> frames_for_duration(const std::string& what, double duration_s, double rate_hz) {
    const double frames = std::ceil(duration_s * rate_hz);  // NaN fails both comparisons
    if (!(frames >= 1 && frames <= static_cast<double>(kMaxFrames))) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "%.15g frames at %g Hz; a run has 1 to %lld frames (at most %g s at this rate)",
                      frames, rate_hz, static_cast<long long>(kMaxFrames), static_cast<double>(kMaxFrames) / rate_hz);
        return Error{what + ": " + buf};
    }
    return static_cast<std::int64_t>(frames);
}

Result<stereo::Extent> parse_size(const std::string& flag, const std::string& text) {
    const auto x = text.find('x');
    auto bad = [&](const char* problem) {
        return Error{flag + " " + text + ": " + problem +
                     "; expected WIDTHxHEIGHT in pixels, each side 16 to 8192, e.g. 960x540"};
    };
    if (x == std::string::npos) return bad("not a size");
    std::int64_t side[2] = {0, 0};
    const std::string_view parts[2] = {std::string_view(text).substr(0, x), std::string_view(text).substr(x + 1)};
    for (int i = 0; i < 2; ++i) {
        const char* end = parts[i].data() + parts[i].size();
        auto [p, ec] = std::from_chars(parts[i].data(), end, side[i]);
        if (parts[i].empty() || p != end || (ec != std::errc() && ec != std::errc::result_out_of_range))
            return bad("not a size");
        if (ec == std::errc::result_out_of_range || side[i] < 16 || side[i] > 8192) return bad("out of range");
    }
    return stereo::Extent{static_cast<int>(side[0]), static_cast<int>(side[1])};
}

Result<stereo::OutputMode> parse_mode(const std::string& text) {
    if (auto m = stereo::parse_output_mode(text)) return *m;
    return Error{"unknown output mode '" + text + "'; choose one of: " + stereo::output_mode_list()};
}

}  // namespace vergence::application
