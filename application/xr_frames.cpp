#include "application/xr_frames.h"

#include <climits>
#include <cmath>
#include <cstdio>

#include "base/input_file.h"
#include "devices/record/tum.h"

namespace vergence::application {
namespace {

using runtime::xr::EyeView;

// 17 significant digits: a double reads back as itself.
std::string exact(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

constexpr std::size_t kViewWords = 11;  // px py pz qx qy qz qw left right up down
constexpr std::size_t kFrameWords = 7;  // t, time, period, should_render, width, height, space

}  // namespace

Result<XrFramesWriter> XrFramesWriter::create(const std::string& path) {
    auto w = LineWriter::create(path);
    if (!w) return w.error();
    XrFramesWriter out(std::move(*w));
    if (auto s = out.out_.write("# vergence xr-frames 1: t predicted_display_time period should_render width height "
                                "space, then per view px py pz qx qy qz qw left right up down");
        !s)
        return s.error();
    return out;
}

Status XrFramesWriter::write(Duration since_start, const XrFrameRecord& f) {
    std::string line = devices::record::format_seconds(since_start) + "\t" + std::to_string(f.predicted_display_time) +
                       "\t" + std::to_string(f.predicted_display_period) + "\t" + (f.should_render ? "1" : "0") + "\t" +
                       std::to_string(f.width) + "\t" + std::to_string(f.height) + "\t" + f.base_space;
    for (const EyeView& v : f.views)
        for (double x : {v.position.x, v.position.y, v.position.z, v.orientation.x, v.orientation.y, v.orientation.z,
                         v.orientation.w, v.angle_left, v.angle_right, v.angle_up, v.angle_down})
            line += "\t" + exact(x);
    return out_.write(line);
}

Result<XrFrames> read_xr_frames(const std::string& path) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    return parse_xr_frames(*text, path);
}

Result<XrFrames> parse_xr_frames(std::string_view text, const std::string& path) {
    XrFrames out;
    for (const Line& line : split_lines(text)) {
        if (line.text.empty() || line.text.front() == '#') continue;
        if (line.unterminated) {
            out.warnings.push_back(where(path, line.number) + "the last frame" + std::string(kCutShort));
            break;
        }
        const auto bad = [&](const std::string& why) { return Error{where(path, line.number) + why}; };
        const std::vector<std::string_view> w = split_words(line.text, "\t");
        if (w.size() < kFrameWords || (w.size() - kFrameWords) % kViewWords != 0)
            return bad("expected 7 frame fields and 11 per view, found " + std::to_string(w.size()) + " fields");
        XrFrameRecord f;
        Duration t = 0;
        std::uint64_t predicted = 0, period = 0;
        int width = 0, height = 0;
        if (!devices::record::parse_seconds(w[0], t)) return bad("the time is not seconds: " + std::string(w[0]));
        if (!parse_whole(w[1], predicted) || !parse_whole(w[2], period) || predicted > INT64_MAX || period > INT64_MAX)
            return bad("the predicted display time and period must be whole nanoseconds");
        if ((w[3] != "0" && w[3] != "1")) return bad("should_render must be 0 or 1");
        if (!parse_whole(w[4], width) || !parse_whole(w[5], height) || width < 1 || height < 1 || width > 16384 ||
            height > 16384)
            return bad("the view size must be 1 to 16384 pixels each way");
        if (w[6] != "local" && w[6] != "stage") return bad("the space must be local or stage");
        if (!out.frames.empty() && t <= out.frames.back().display_time) return bad("the frames' times must increase");
        f.display_time = t;
        f.predicted_display_time = static_cast<std::int64_t>(predicted);
        f.predicted_display_period = static_cast<std::int64_t>(period);
        f.should_render = w[3] == "1";
        f.width = width;
        f.height = height;
        f.base_space = std::string(w[6]);
        for (std::size_t v = kFrameWords; v < w.size(); v += kViewWords) {
            double x[kViewWords];
            for (std::size_t i = 0; i < kViewWords; ++i)
                if (!vergence::parse_number(w[v + i], x[i])) return bad("not a number: " + std::string(w[v + i]));
            EyeView e;
            e.position = {x[0], x[1], x[2]};
            e.orientation = glm::dquat(x[6], x[3], x[4], x[5]);
            const double norm = glm::length(e.orientation);
            if (!(std::abs(norm - 1.0) < 1e-3)) return bad("a view's orientation is not a unit quaternion");
            for (int i = 7; i < 11; ++i)
                if (!(std::abs(x[i]) < 1.57)) return bad("a field-of-view angle is not within (-pi/2, pi/2)");
            if (!(x[7] < x[8]) || !(x[10] < x[9])) return bad("a field of view is empty (left >= right or down >= up)");
            e.angle_left = x[7];
            e.angle_right = x[8];
            e.angle_up = x[9];
            e.angle_down = x[10];
            f.views.push_back(e);
        }
        if (f.views.size() != 2) return bad("a frame must have two views (primary stereo)");
        out.frames.push_back(std::move(f));
    }
    if (out.frames.empty()) return Error{path + ": no frames"};
    return out;
}

}  // namespace vergence::application
