// libFuzzer target for the command line's numbers (application/options.h): the input is one
// flag's text, read as every kind of numeric value a flag takes. Whatever is accepted is a
// finite number inside its range (a whole number for counts, sides 16..8192 for a size, each
// component in its own range), and every refusal names the flag and repeats the text (else
// abort). Seeded with values at and past the edges.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "application/options.h"

using namespace vergence::application;

namespace {

template <class T>
void check_error(const vergence::Result<T>& r, const std::string& flag, const std::string& text) {
    if (!r && r.error().message.rfind(flag + " " + text + ": ", 0) != 0) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    constexpr NumberRange kRate{1, 1000, "Hz"}, kOpen{0, 1e9, "s", true};
    for (const NumberRange& range : {kRate, kOpen}) {
        const auto v = parse_number("--rate", text, range);
        check_error(v, "--rate", text);
        if (v && (!std::isfinite(v.value()) || v.value() < range.min || v.value() > range.max ||
                  (range.above_min && v.value() == range.min)))
            std::abort();
    }
    const auto n = parse_whole_number("--frames", text, 0, kMaxFrames);
    check_error(n, "--frames", text);
    if (n && (n.value() < 0 || n.value() > kMaxFrames)) std::abort();
    const auto s = parse_size("--size", text);
    check_error(s, "--size", text);
    if (s && (s->width < 16 || s->width > 8192 || s->height < 16 || s->height > 8192)) std::abort();
    constexpr NumberRange kSide{0.01, 100, "m"};
    const auto screen = parse_numbers<3>("--screen", text, {{{"W", kSide}, {"H", kSide}, {"D", kSide}}});
    check_error(screen, "--screen", text);
    if (screen)
        for (double c : screen.value())
            if (!(c >= kSide.min && c <= kSide.max)) std::abort();
    const auto ray = parse_numbers<6>("--ray", text);
    check_error(ray, "--ray", text);
    if (ray)
        for (double c : ray.value())
            if (!std::isfinite(c)) std::abort();
    const auto frames =
        frames_for_duration("--duration " + text, n ? static_cast<double>(n.value()) * 1e-3 : std::nan(""), 90);
    if (frames && (frames.value() < 1 || frames.value() > kMaxFrames)) std::abort();
    return 0;
}
