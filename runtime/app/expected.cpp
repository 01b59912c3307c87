#include "runtime/app/expected.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "runtime/frame_stats.h"

namespace vergence::app {

using nlohmann::json;

Status write_expected(const std::string& path, const std::vector<FrameOutput>& frames) {
    json j;
    j["format"] = "vergence-expected";
    j["version"] = 1;
    j["frames"] = json::array();
    for (const FrameOutput& f : frames)
        j["frames"].push_back({{"index", f.index},
                               {"display_time_ns", f.display_time},
                               {"head", {{"position", {f.head_position.x, f.head_position.y, f.head_position.z}},
                                         {"orientation", {f.head_orientation.w, f.head_orientation.x,
                                                          f.head_orientation.y, f.head_orientation.z}},
                                         {"origin", f.head_origin}}},
                               {"channels", f.channels},
                               {"hash", runtime::hash_hex(f.hash)}});
    const std::string tmp = path + ".part";
    {
        std::ofstream out(tmp);
        out << j.dump(1) << '\n';
        if (!out) return Error{"cannot write " + path};
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) return Error{"cannot write " + path};
    return {};
}

Result<std::vector<FrameOutput>> read_expected(const std::string& path) {
    std::ifstream in(path);
    if (!in) return Error{"cannot read " + path};
    std::vector<FrameOutput> out;
    try {
        const json j = json::parse(in);
        for (const json& f : j.at("frames")) {
            FrameOutput o;
            o.index = f.at("index").get<std::int64_t>();
            o.display_time = f.at("display_time_ns").get<std::int64_t>();
            const auto& p = f.at("head").at("position");
            const auto& q = f.at("head").at("orientation");
            o.head_position = {p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()};
            o.head_orientation = glm::dquat(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(),
                                            q.at(3).get<double>());
            o.head_origin = f.at("head").at("origin").get<std::string>();
            o.channels = f.at("channels").get<std::map<std::string, double>>();
            o.hash = std::stoull(f.at("hash").get<std::string>(), nullptr, 16);
            out.push_back(std::move(o));
        }
    } catch (const std::exception& e) {
        return Error{path + ": not an expected-outputs file (" + e.what() + ")"};
    }
    return out;
}

namespace {

std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

}  // namespace

std::optional<std::string> first_difference(const std::vector<FrameOutput>& expected,
                                            const std::vector<FrameOutput>& actual) {
    const std::size_t n = std::min(expected.size(), actual.size());
    for (std::size_t i = 0; i < n; ++i) {
        const FrameOutput &e = expected[i], &a = actual[i];
        const std::string at = "frame " + std::to_string(e.index) + ": ";
        if (e.display_time != a.display_time)
            return at + "display time " + std::to_string(a.display_time) + " ns, expected " + std::to_string(e.display_time);
        for (int k = 0; k < 3; ++k)
            if (e.head_position[k] != a.head_position[k])
                return at + "head position[" + std::to_string(k) + "] is " + num(a.head_position[k]) + ", expected " +
                       num(e.head_position[k]);
        for (int k = 0; k < 4; ++k)
            if (e.head_orientation[k] != a.head_orientation[k])
                return at + "head orientation differs (" + num(a.head_orientation[k]) + " vs " +
                       num(e.head_orientation[k]) + ")";
        if (e.head_origin != a.head_origin)
            return at + "head pose was " + a.head_origin + ", expected " + e.head_origin;
        for (const auto& [name, v] : e.channels) {
            const auto it = a.channels.find(name);
            if (it == a.channels.end()) return at + "channel " + name + " is missing";
            if (it->second != v) return at + "channel " + name + " is " + num(it->second) + ", expected " + num(v);
        }
        for (const auto& [name, v] : a.channels)
            if (!e.channels.contains(name)) return at + "channel " + name + " was not expected";
        // A run without rendering (--no-render) has no pixels to compare: hash 0.
        if (a.hash != 0 && e.hash != a.hash)
            return at + "frame hash " + runtime::hash_hex(a.hash) + ", expected " + runtime::hash_hex(e.hash);
    }
    if (expected.size() != actual.size())
        return "the run has " + std::to_string(actual.size()) + " frames, expected " + std::to_string(expected.size());
    return std::nullopt;
}

}  // namespace vergence::app
