#include "runtime/app/options.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace vergence::app {
namespace {

bool parse_double(std::string_view s, double& out) {
    if (s.empty()) return false;
    const char* end = s.data() + s.size();
    auto [p, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc() && p == end && std::isfinite(out);
}

}  // namespace

int fail(const std::string& message) {
    std::fprintf(stderr, "vergence: error: %s\n", message.c_str());
    return 2;
}

Result<stereo::Extent> parse_size(const std::string& flag, const std::string& text) {
    const auto x = text.find('x');
    auto bad = [&] {
        return Error{flag + " " + text + ": expected WIDTHxHEIGHT in pixels, e.g. 960x540"};
    };
    if (x == std::string::npos) return bad();
    int w = 0, h = 0;
    const char* b = text.data();
    auto r1 = std::from_chars(b, b + x, w);
    auto r2 = std::from_chars(b + x + 1, b + text.size(), h);
    if (r1.ec != std::errc() || r1.ptr != b + x || r2.ec != std::errc() || r2.ptr != b + text.size())
        return bad();
    if (w < 16 || h < 16 || w > 8192 || h > 8192)
        return Error{flag + " " + text + ": each side must be between 16 and 8192 pixels"};
    return stereo::Extent{w, h};
}

template <std::size_t N>
Result<std::array<double, N>> parse_numbers(const std::string& flag, const std::string& text) {
    std::array<double, N> out{};
    std::size_t start = 0;
    for (std::size_t i = 0; i < N; ++i) {
        const std::size_t comma = i + 1 < N ? text.find(',', start) : text.size();
        if (comma == std::string::npos || !parse_double(std::string_view(text).substr(start, comma - start), out[i]))
            return Error{flag + " " + text + ": expected " + std::to_string(N) +
                         " comma-separated numbers"};
        start = comma + 1;
    }
    return out;
}

template Result<std::array<double, 3>> parse_numbers<3>(const std::string&, const std::string&);
template Result<std::array<double, 4>> parse_numbers<4>(const std::string&, const std::string&);
template Result<std::array<double, 6>> parse_numbers<6>(const std::string&, const std::string&);

Result<stereo::OutputMode> parse_mode(const std::string& text) {
    if (auto m = stereo::parse_output_mode(text)) return *m;
    return Error{"unknown output mode '" + text + "'; choose one of: " + stereo::output_mode_list()};
}

}  // namespace vergence::app
