#include "application/stats_report.h"

#include <cstdio>
#include <fstream>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "application/options.h"
#include "base/version.h"

namespace vergence::application {
namespace {

using Field = double (*)(const runtime::FrameRecord&);

struct Metric {
    const char* name;
    const char* label;
    Field get;
};

// The timings summarized, in the printed order.
const std::array<Metric, FrameSummary::kMetrics>& metrics() {
    static const std::array<Metric, FrameSummary::kMetrics> m = {{
        {"update_ms", "update", [](const runtime::FrameRecord& f) { return f.update_ms; }},
        {"render_cpu_ms", "render CPU", [](const runtime::FrameRecord& f) { return f.render_cpu_ms; }},
        {"gpu_ms", "GPU (glFinish)", [](const runtime::FrameRecord& f) { return f.gpu_ms; }},
        {"output_ms", "read-back+write", [](const runtime::FrameRecord& f) { return f.output_ms; }},
        {"frame_ms", "frame", [](const runtime::FrameRecord& f) { return f.frame_ms; }},
        {"interval_ms", "frame interval", [](const runtime::FrameRecord& f) { return f.interval_ms; }},
    }};
    return m;
}

runtime::Percentiles over(const std::vector<runtime::FrameRecord>& frames, const Field& get, bool skip_first) {
    std::vector<double> v;
    for (std::size_t i = skip_first ? 1 : 0; i < frames.size(); ++i) v.push_back(get(frames[i]));
    return runtime::percentiles(std::move(v));
}

}  // namespace

Status write_stats_json(const std::string& path, const RunInfo& info, const std::vector<runtime::FrameRecord>& frames) {
    using nlohmann::json;
    json j;
    j["version"] = kVersion;
    j["scene"] = info.scene;
    if (!info.screen.empty()) j["screen"] = info.screen;
    j["mode"] = info.mode;
    j["tracker"] = info.tracker;
    j["clock"] = info.clock;
    j["context"] = info.context;
    j["stereo_pass"] = info.stereo_pass;
    j["eye_size"] = {info.eye_width, info.eye_height};
    j["frame_size"] = {info.frame_width, info.frame_height};
    j["display_rate_hz"] = info.display_rate_hz;
    j["update_rate_hz"] = info.update_rate_hz;
    j["ipd_mm"] = info.ipd_mm;
    j["auto_parallax"] = info.auto_parallax;
    if (info.render_every > 1) j["render_every"] = info.render_every;
    j["frames"] = frames.size();
    j["fixed_steps"] = info.fixed_steps;
    j["dropped_steps"] = info.dropped_steps;
    j["late_frames"] = info.late_frames;
    j["dropped_slots"] = info.dropped_slots;
    if (!info.stopped_by.empty()) j["stopped_by"] = info.stopped_by;
    json summary = json::object();
    for (const auto& m : metrics()) {
        const auto p = over(frames, m.get, std::string(m.name) == "interval_ms");
        summary[m.name] = {{"median", p.median}, {"p95", p.p95}, {"p99", p.p99}, {"max", p.max}, {"mean", p.mean}};
    }
    j["summary"] = summary;
    std::int64_t over_budget = 0;
    json hashes = json::array();
    for (const auto& f : frames) {
        over_budget += f.over_budget ? 1 : 0;
        hashes.push_back(runtime::hash_hex(f.hash));
    }
    // The per-frame list is written a frame at a time, into the place of a marker: as one
    // JSON value it cost about 7 KB a frame at the end of the run (150 MB for 20,000 frames).
    auto frame_json = [](const runtime::FrameRecord& f) {
        return json{{"index", f.index},
                    {"display_time_ns", f.display_time},
                    {"hash", runtime::hash_hex(f.hash)},
                    {"fixed_steps", f.fixed_steps},
                    {"dropped_slots", f.dropped_slots},
                    {"late", f.late},
                    {"update_ms", f.update_ms},
                    {"render_cpu_ms", f.render_cpu_ms},
                    {"gpu_ms", f.gpu_ms},
                    {"output_ms", f.output_ms},
                    {"frame_ms", f.frame_ms},
                    {"interval_ms", f.interval_ms},
                    {"mode", f.mode},
                    {"fog", f.fog},
                    {"ipd_mm", f.ipd_mm},
                    {"eye_separation_mm", f.eye_separation_mm},
                    {"convergence_m", f.convergence_m},
                    {"parallax_near_mm", f.parallax_near_mm},
                    {"parallax_far_mm", f.parallax_far_mm},
                    {"parallax_near_deg", f.parallax_near_deg},
                    {"parallax_far_deg", f.parallax_far_deg},
                    {"over_budget", f.over_budget},
                    {"drawn", f.drawn},
                    {"culled", f.culled},
                    {"triangles", f.triangles},
                    {"draw_calls", f.draw_calls},
                    {"upload_bytes", f.upload_bytes},
                    {"latch_to_display_ms", f.latch_to_display_ms}};
    };
    j["over_budget_frames"] = over_budget;
    j["frame_hashes"] = hashes;
    const std::string marker = "\x01per_frame\x01";  // a string no field holds
    j["per_frame"] = marker;
    if (!info.pick_events.empty()) {
        json events = json::array(), moved = json::object();
        for (const auto& r : info.pick_events) {
            const auto& e = r.event;
            events.push_back({{"pointer", r.pointer},
                              {"kind", e.kind == interaction::ManipulationEvent::Kind::pick ? "pick" : "drop"},
                              {"manipulation", std::string(interaction::manipulation_name(e.manipulation))},
                              {"node", e.node},
                              {"shape", e.shape},
                              {"step", e.step},
                              {"point", {e.point.x, e.point.y, e.point.z}}});
        }
        for (const auto& m : info.moved) {
            // Position and rotation of the world matrix (its scale divided out of the columns).
            glm::dmat3 r(m.world);
            for (int c = 0; c < 3; ++c) r[c] = glm::normalize(r[c]);
            const glm::dquat q = glm::quat_cast(r);
            moved[m.name] = {{"position", {m.world[3].x, m.world[3].y, m.world[3].z}},
                             {"orientation", {q.w, q.x, q.y, q.z}}};
        }
        j["interaction"] = {{"events", events}, {"moved", moved}};
    }
    if (info.xr) j["xr"] = json::parse(*info.xr);
    if (info.cluster) j["cluster"] = json::parse(*info.cluster);

    const std::string text = j.dump(1);
    const std::size_t at = text.find(json(marker).dump());
    const std::string tmp = path + ".part";
    {
        std::ofstream out(tmp);
        // As dump(1) writes an array one level in: "[", each element on its own line two
        // spaces in (its own lines one more), "\n ]"; "[]" when empty.
        out << text.substr(0, at) << '[';
        for (std::size_t i = 0; i < frames.size(); ++i) {
            std::string element = frame_json(frames[i]).dump(1);
            for (std::size_t nl = element.find('\n'); nl != std::string::npos; nl = element.find('\n', nl + 3))
                element.replace(nl, 1, "\n  ");
            out << (i ? ",\n  " : "\n  ") << element;
        }
        out << (frames.empty() ? "]" : "\n ]") << text.substr(at + json(marker).dump().size()) << '\n';
        if (!out) {
            std::remove(tmp.c_str());
            return Error{"cannot write " + path};
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        return Error{"cannot write " + path};
    }
    return {};
}

void FrameSummary::add(const runtime::FrameRecord& f) {
    std::array<double, kMetrics> t{};
    for (std::size_t m = 0; m < kMetrics; ++m) t[m] = metrics()[m].get(f);
    const auto n = static_cast<std::uint64_t>(frames_++);
    if (n < capacity_) {
        timings_.push_back(t);
        if (n == 0) first_held_ = true;
    } else {
        // Algorithm R: frame n replaces a held one with probability capacity / (n + 1).
        std::uint64_t z = (rng_ += 0x9e3779b97f4a7c15);  // splitmix64
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9;
        z = (z ^ (z >> 27)) * 0x94d049bb133111eb;
        z ^= z >> 31;
        const std::uint64_t j = z % (n + 1);
        if (j < capacity_) {
            timings_[j] = t;
            if (j == 0) first_held_ = false;
        }
    }
    over_budget += f.over_budget ? 1 : 0;
    if (f.parallax_near_mm < near_mm) {
        near_mm = f.parallax_near_mm;
        near_deg = f.parallax_near_deg;
    }
    if (f.parallax_far_mm > far_mm) {
        far_mm = f.parallax_far_mm;
        far_deg = f.parallax_far_deg;
    }
    eye_separation_mm = f.eye_separation_mm;
}

runtime::Percentiles FrameSummary::percentiles(std::size_t m) const {
    const bool skip_first = first_held_ && std::string(metrics()[m].name) == "interval_ms";
    std::vector<double> v;
    v.reserve(timings_.size());
    for (std::size_t i = skip_first ? 1 : 0; i < timings_.size(); ++i) v.push_back(timings_[i][m]);
    return runtime::percentiles(std::move(v));
}

void print_summary(const RunInfo& info, const FrameSummary& frames) {
    std::printf("%s: %lld frames of %s, %s, %dx%d per eye (%dx%d frame), %s clock\n", program_name(),
                static_cast<long long>(frames.frames()), info.scene.c_str(), info.mode.c_str(), info.eye_width,
                info.eye_height, info.frame_width, info.frame_height, info.clock.c_str());
    std::printf("  context: %s\n", info.context.c_str());
    if (info.render_every > 1)
        std::printf("  drawn:  1 frame in %lld (frames 0, %lld, %lld, ...); the others ran undrawn (hash 0)\n",
                    static_cast<long long>(info.render_every), static_cast<long long>(info.render_every),
                    static_cast<long long>(2 * info.render_every));
    std::printf("  %-16s %9s %9s %9s  (ms)%s\n", "", "median", "p95", "p99",
                frames.held() < static_cast<std::size_t>(frames.frames()) ? " of a uniform sample of frames" : "");
    for (std::size_t m = 0; m < FrameSummary::kMetrics; ++m) {
        const auto p = frames.percentiles(m);
        std::printf("  %-16s %9.3f %9.3f %9.3f\n", metrics()[m].label, p.median, p.p95, p.p99);
    }
    std::printf("  late frames %lld, dropped slots %lld, fixed steps %lld (dropped %lld)\n",
                static_cast<long long>(info.late_frames), static_cast<long long>(info.dropped_slots),
                static_cast<long long>(info.fixed_steps), static_cast<long long>(info.dropped_steps));
    std::printf(
        "  parallax: most crossed %.1f mm (%.2f deg), most uncrossed %.1f mm (%.2f deg), "
        "eye separation %.1f mm%s; over budget in %lld frames\n",
        frames.near_mm, frames.near_deg, frames.far_mm, frames.far_deg, frames.eye_separation_mm,
        info.auto_parallax ? " (auto)" : "", static_cast<long long>(frames.over_budget));
    // With --render-every N the frames written are 0, N, 2N, ...
    const long long last_written = (info.frames_written - 1) * info.render_every;
    const std::string every = info.render_every > 1 ? " (1 in " + std::to_string(info.render_every) + ")" : "";
    for (const std::string& dir : info.screen_dirs) {
        if (info.frames_written > 0)
            std::printf("  frames: %s/frame_%05d.png .. frame_%05lld.png%s\n", dir.c_str(), 0, last_written,
                        every.c_str());
        std::printf("  stats:  %s/stats.json\n", dir.c_str());
    }
    if (!info.output_dir.empty() && info.screen_dirs.empty()) {
        if (info.frames_written > 0)
            std::printf("  frames: %s/frame_%05d.png .. frame_%05lld.png%s\n", info.output_dir.c_str(), 0, last_written,
                        every.c_str());
        std::printf("  stats:  %s/stats.json\n", info.output_dir.c_str());
    }
}

}  // namespace vergence::application
