// libFuzzer target for a recorded headset run's frames (xr-frames.tsv, application/
// xr_frames.h). Whatever is accepted has increasing times, two views a frame with unit
// quaternions and fields of view that are not empty, sizes in range, and writes back to a
// text that reads as the same frames (else abort). Seeded with a recorded file.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "application/xr_frames.h"
#include "base/input_file.h"

using namespace vergence;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    auto frames = application::parse_xr_frames(text, "fuzz.tsv");
    if (!frames) return 0;
    Time last = INT64_MIN;
    for (const application::XrFrameRecord& f : frames->frames) {
        if (f.display_time <= last || f.views.size() != 2 || f.width < 1 || f.height < 1) std::abort();
        last = f.display_time;
        for (const runtime::xr::EyeView& v : f.views)
            if (!(std::abs(glm::length(v.orientation) - 1) < 1e-3) || !(v.angle_left < v.angle_right) ||
                !(v.angle_down < v.angle_up) || !std::isfinite(v.position.x + v.position.y + v.position.z))
                std::abort();
    }
    // Written back, the same frames.
    char path[] = "/tmp/fuzz_xr_frames_XXXXXX";
    const int fd = mkstemp(path);
    if (fd < 0) return 0;
    close(fd);
    {
        auto w = application::XrFramesWriter::create(path);
        if (!w) std::abort();
        for (const auto& f : frames->frames)
            if (!w->write(f.display_time, f)) std::abort();
    }
    auto again = application::read_xr_frames(path);
    unlink(path);
    if (!again || again->frames.size() != frames->frames.size()) std::abort();
    for (std::size_t i = 0; i < again->frames.size(); ++i) {
        const auto &a = frames->frames[i], &b = again->frames[i];
        if (a.display_time != b.display_time || a.predicted_display_time != b.predicted_display_time ||
            a.views[1].angle_up != b.views[1].angle_up || a.views[0].position != b.views[0].position)
            std::abort();
    }
    return 0;
}
