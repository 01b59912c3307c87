#include "application/expected.h"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "application/output_dir.h"
#include "base/input_file.h"
#include "devices/record/json_fields.h"
#include "runtime/frame_stats.h"

namespace vergence::application {

using nlohmann::json;

Status write_expected(const std::string& path, const std::vector<FrameOutput>& frames,
                      std::optional<stereo::Extent> eye_size) {
    json j;
    j["format"] = "vergence-expected";
    j["version"] = 1;
    if (eye_size) j["eye_size"] = {eye_size->width, eye_size->height};
    j["frames"] = json::array();
    for (const FrameOutput& f : frames)
        j["frames"].push_back(
            {{"index", f.index},
             {"display_time_ns", f.display_time},
             {"head",
              {{"position", {f.head_position.x, f.head_position.y, f.head_position.z}},
               {"orientation",
                {f.head_orientation.w, f.head_orientation.x, f.head_orientation.y, f.head_orientation.z}},
               {"origin", f.head_origin}}},
             {"channels", f.channels},
             {"hash", runtime::hash_hex(f.hash)}});
    const std::string tmp = path + ".part";
    bool written = false;
    {
        std::ofstream out(tmp);
        out << j.dump(1) << '\n';
        out.flush();
        written = static_cast<bool>(out);
    }
    if (!written || std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());  // no partial file is left
        return Error{"cannot write " + path};
    }
    return {};
}

Status check_expected_output(const std::string& path) {
    // write_expected writes PATH.part and renames it: a .part a killed run left is written over.
    return check_output_file(path, path + ".part");
}

Result<ExpectedOutputs> read_expected(const std::string& path) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    auto parsed = devices::record::parse_json(*text, path);
    if (!parsed) return parsed.error();
    const json& j = *parsed;
    const std::string what = ": not an expected-outputs file (replay --write-expected writes one)";
    if (!j.is_object() || !j.contains("format") || j["format"] != "vergence-expected") return Error{path + what};
    using devices::record::JsonFields;
    JsonFields top(j, path + ": ");
    if (const std::int64_t v = top.whole("version", 1, 1); top.error() || v != 1)
        return top.error() ? *top.error() : Error{path + ": no \"version\": 1" + what};
    if (!j.contains("frames") || !j["frames"].is_array()) return Error{path + ": no \"frames\" list" + what};
    ExpectedOutputs file;
    if (j.contains("eye_size")) {
        const json& e = j["eye_size"];
        auto side = [](const json& v) {
            return v.is_number_integer() && v.get<std::int64_t>() >= 1 && v.get<std::int64_t>() <= 65536;
        };
        if (!e.is_array() || e.size() != 2 || !side(e[0]) || !side(e[1]))
            return Error{path + ": \"eye_size\" is " + e.dump() + "; expected [WIDTH, HEIGHT], whole pixels"};
        file.eye_size = stereo::Extent{e[0].get<int>(), e[1].get<int>()};
    }
    std::vector<FrameOutput>& out = file.frames;
    for (const json& f : j["frames"]) {
        const std::string which = path + ": frame " + std::to_string(out.size()) + ": ";
        if (!f.is_object()) return Error{which + "is not an object" + what};
        for (const char* key : {"index", "display_time_ns", "head", "channels", "hash"})
            if (!f.contains(key)) return Error{which + "no \"" + key + "\"" + what};
        if (!f["head"].is_object()) return Error{which + "\"head\" is not an object" + what};
        for (const char* key : {"position", "orientation", "origin"})
            if (!f["head"].contains(key)) return Error{which + "head: no \"" + key + "\"" + what};
        JsonFields fields(f, which), head(f["head"], which + "head: ");
        FrameOutput o;
        o.index = fields.whole("index", 0, std::numeric_limits<std::int64_t>::max());
        o.display_time = fields.whole("display_time_ns", std::numeric_limits<std::int64_t>::min(),
                                      std::numeric_limits<std::int64_t>::max());
        const std::string hash = fields.text("hash");
        const std::vector<double> p = head.numbers("position", 3), q = head.numbers("orientation", 4);
        o.head_origin = head.text("origin");
        if (fields.error()) return *fields.error();
        if (head.error()) return *head.error();
        if (o.index != static_cast<std::int64_t>(out.size()))
            return Error{which + "its \"index\" is " + std::to_string(o.index) + "; frames are listed in order from 0"};
        const auto [end, ec] = std::from_chars(hash.data(), hash.data() + hash.size(), o.hash, 16);
        if (hash.size() != 16 || ec != std::errc() || end != hash.data() + hash.size())
            return Error{which + "\"hash\" is \"" + hash + "\"; expected 16 hex digits"};
        o.head_position = {p[0], p[1], p[2]};
        o.head_orientation = glm::dquat(q[0], q[1], q[2], q[3]);
        const json& channels = f["channels"];
        if (!channels.is_object()) return Error{which + "\"channels\" is not an object of numbers"};
        for (const auto& [name, v] : channels.items()) {
            if (!v.is_number()) return Error{which + "channel \"" + name + "\" is " + v.dump() + "; expected a number"};
            o.channels[name] = v.get<double>();
        }
        out.push_back(std::move(o));
    }
    return file;
}

Status check_expected_size(const std::string& path, const ExpectedOutputs& expected, stereo::Extent eye_size) {
    if (!expected.eye_size || *expected.eye_size == eye_size) return {};
    const stereo::Extent e = *expected.eye_size;
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  ": its frame hashes were drawn at %dx%d per eye and this run draws %dx%d; hashes compare only at "
                  "the size they were written at: replay with --size %dx%d (or with --no-render, which checks all "
                  "but the hashes)",
                  e.width, e.height, eye_size.width, eye_size.height, e.width, e.height);
    return Error{path + buf};
}

namespace {

std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

}  // namespace

std::optional<std::string> first_difference(const std::vector<FrameOutput>& expected,
                                            const std::vector<FrameOutput>& actual, const std::string& hash_note) {
    const std::size_t n = std::min(expected.size(), actual.size());
    for (std::size_t i = 0; i < n; ++i) {
        const FrameOutput &e = expected[i], &a = actual[i];
        const std::string at = "frame " + std::to_string(e.index) + ": ";
        if (e.display_time != a.display_time)
            return at + "display time " + std::to_string(a.display_time) + " ns, expected " +
                   std::to_string(e.display_time);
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
        // A frame either run did not draw (--no-render, --render-every) has no pixels to compare: hash 0.
        if (a.hash != 0 && e.hash != 0 && e.hash != a.hash)
            return at + "frame hash " + runtime::hash_hex(a.hash) + ", expected " + runtime::hash_hex(e.hash) +
                   hash_note;
    }
    if (expected.size() != actual.size())
        return "the run has " + std::to_string(actual.size()) + " frames, expected " + std::to_string(expected.size());
    return std::nullopt;
}

std::size_t hashes_compared(const std::vector<FrameOutput>& expected, const std::vector<FrameOutput>& actual) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < std::min(expected.size(), actual.size()); ++i) n += expected[i].hash && actual[i].hash;
    return n;
}

}  // namespace vergence::application
