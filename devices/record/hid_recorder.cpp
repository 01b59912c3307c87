#include "devices/record/hid_recorder.h"
#include "base/input_file.h"

#include <array>
#include <cstdio>
#include <limits>
#include <sstream>

namespace vergence::devices::record {
namespace {

// Seconds in an E: line: at most what a Duration of nanoseconds holds (292 years).
constexpr std::int64_t kMaxEventSeconds = std::numeric_limits<Duration>::max() / kNanosPerSecond - 1;

// "len b0 b1 ..." -> bytes, checking the length.
Result<std::vector<std::uint8_t>> counted_bytes(const std::vector<std::string_view>& w, std::size_t first,
                                                const std::string& at) {
    std::size_t len = 0;
    if (first >= w.size()) return Error{at + "expected a byte count"};
    if (!parse_whole(w[first], len)) return Error{at + "expected a byte count, got '" + std::string(w[first]) + "'"};
    if (w.size() - first - 1 != len)
        return Error{at + "the count says " + std::to_string(len) + " bytes but " +
                     std::to_string(w.size() - first - 1) + " follow"};
    std::vector<std::uint8_t> out(len);
    for (std::size_t k = 0; k < len; ++k)
        if (!parse_hex_byte(w[first + 1 + k], out[k]))
            return Error{at + "'" + std::string(w[first + 1 + k]) + "' is not a hex byte"};
    return out;
}

// An "I:" line's words: bus, vendor and product in hex, each 0..ffff (`l`: the line, for the message).
Result<std::array<std::uint16_t, 3>> id_line(const std::vector<std::string_view>& w, std::string_view l,
                                             const std::string& at) {
    std::uint32_t bus = 0, vid = 0, pid = 0;
    if (w.size() != 3 || !parse_hex(w[0], bus) || !parse_hex(w[1], vid) || !parse_hex(w[2], pid) || bus > 0xFFFF ||
        vid > 0xFFFF || pid > 0xFFFF)
        return Error{at + "expected 'I: <bus> <vendor> <product>' in hex, each 0..ffff, got '" + std::string(l) + "'"};
    return std::array<std::uint16_t, 3>{static_cast<std::uint16_t>(bus), static_cast<std::uint16_t>(vid),
                                        static_cast<std::uint16_t>(pid)};
}

// An "E:" line's words: the time (seconds, a dot, six digits of microseconds), no earlier than
// `last_t`, then the counted bytes.
Result<HidEvent> event_line(const std::vector<std::string_view>& w, const std::string& at, Duration last_t) {
    if (w.empty()) return Error{at + "expected 'E: <seconds>.<microseconds> <count> <bytes>'"};
    const auto dot = w[0].find('.');
    std::int64_t sec = 0, usec = 0;
    if (dot == std::string_view::npos || !parse_whole(w[0].substr(0, dot), sec) || w[0].size() - dot - 1 != 6 ||
        !parse_whole(w[0].substr(dot + 1), usec))
        return Error{at + "the time '" + std::string(w[0]) + "' is not <seconds>.<6 digits>"};
    if (sec > kMaxEventSeconds)
        return Error{at + "the time '" + std::string(w[0]) + "' is past " + std::to_string(kMaxEventSeconds) +
                     " seconds"};
    const Duration t = sec * kNanosPerSecond + usec * 1000;
    if (t < last_t) return Error{at + "time " + std::string(w[0]) + " is earlier than the event before it"};
    auto bytes = counted_bytes(w, 1, at);
    if (!bytes) return bytes.error();
    return HidEvent{t, std::move(*bytes)};
}

}  // namespace

HidRecordedDevice* HidRecording::find(int index) {
    for (auto& d : devices)
        if (d.index == index) return &d;
    return nullptr;
}

Result<HidRecording> parse_hid_recording(std::string_view text, const std::string& origin) {
    HidRecording rec;
    int current = 0;
    Duration last_t = -1;
    std::map<int, std::size_t> by_index;  // D: number -> rec.devices (a lookup per line must not scan them)
    auto device = [&](int index) -> HidRecordedDevice& {
        const auto [it, added] = by_index.try_emplace(index, rec.devices.size());
        if (added) {
            rec.devices.push_back({});
            rec.devices.back().index = index;
        }
        return rec.devices[it->second];
    };
    for (const Line& line : split_lines(text)) {
        const std::string at = where(origin, line.number);
        std::string_view l = line.text;
        constexpr std::string_view kFeature = "# vergence feature: ";
        if (l.starts_with(kFeature)) {  // a comment to hid-tools: a bad one is skipped, with a word
            auto bytes = counted_bytes(split_words(l.substr(kFeature.size())), 0, at);
            if (bytes && !bytes->empty()) device(current).features[(*bytes)[0]] = std::move(*bytes);
            else rec.warnings.push_back((bytes ? at + "an empty feature report" : bytes.error().message) + "; skipped");
            continue;
        }
        if (l.empty() || l.front() == '#') continue;
        auto fail = [&](Error e) -> Result<HidRecording> {
            if (line.unterminated) {  // a recording killed mid-write: keep what came before
                rec.warnings.push_back(e.message + " (the last line is cut short; it was dropped)");
                return std::move(rec);
            }
            return e;
        };
        if (l.size() < 2 || l[1] != ':')
            return fail(Error{at + "expected a line like 'E: ...', got '" + std::string(l) + "'"});
        const char tag = l[0];
        const std::string_view body = l.size() > 2 ? l.substr(l[2] == ' ' ? 3 : 2) : std::string_view{};
        const auto w = split_words(body);
        switch (tag) {
            case 'D': {
                if (w.size() != 1 || !parse_whole(w[0], current))
                    return fail(Error{at + "expected 'D: <device number>' (0.." +
                                      std::to_string(std::numeric_limits<int>::max()) + "), got '" + std::string(l) +
                                      "'"});
                device(current);
                break;
            }
            case 'R': {
                auto bytes = counted_bytes(w, 0, at);
                if (!bytes) return fail(bytes.error());
                device(current).descriptor = std::move(*bytes);
                break;
            }
            case 'N': device(current).info.name = std::string(body); break;
            case 'P': device(current).info.phys = std::string(body); break;
            case 'I': {
                auto ids = id_line(w, l, at);  // checked before the device is made
                if (!ids) return fail(ids.error());
                HidDeviceInfo& info = device(current).info;
                info.bus = (*ids)[0];
                info.vendor = (*ids)[1];
                info.product = (*ids)[2];
                break;
            }
            case 'E': {
                auto event = event_line(w, at, last_t);
                if (!event) return fail(event.error());
                last_t = event->t;
                device(current).events.push_back(std::move(*event));
                break;
            }
            default: return fail(Error{at + "unknown line type '" + std::string(1, tag) + ":'"});
        }
        // A line cut short by a kill still parses when it is a name, a path, IDs or a device
        // number (R: and E: lines carry their byte count): say that it may be cut.
        if (line.unterminated && tag != 'R' && tag != 'E')
            rec.warnings.push_back(at + "the last line has no line end; if the recording was cut off there, '" +
                                   std::string(l) + "' may be incomplete");
    }
    for (const auto& d : rec.devices)
        if (d.descriptor.empty())
            return Error{origin + ": device " + std::to_string(d.index) + " has no report descriptor (R: line)"};
    if (rec.devices.empty()) return Error{origin + ": no device in the recording (no R: line)"};
    return rec;
}

Result<HidRecording> read_hid_recording(const std::string& path) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    return parse_hid_recording(*text, path);
}

std::string format_hid_event(Duration t, std::span<const std::uint8_t> data) {
    char head[48];
    std::snprintf(head, sizeof head, "%06lld.%06lld %zu", static_cast<long long>(t / kNanosPerSecond),
                  static_cast<long long>(t % kNanosPerSecond / 1000), data.size());
    std::string out = head;
    for (std::uint8_t b : data) {
        out += ' ';
        append_hex_byte(out, b);
    }
    return out;
}

namespace {
// A device's name or path on one line: a line end in it would start a line of its own.
std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}
}  // namespace

Result<HidRecorderWriter> HidRecorderWriter::create(const std::string& path, const HidDeviceInfo& info,
                                                    std::span<const std::uint8_t> descriptor) {
    auto w = LineWriter::create(path);
    if (!w) return w.error();
    HidRecorderWriter out(std::move(*w));
    std::string r = "R: " + std::to_string(descriptor.size());
    for (std::uint8_t b : descriptor) {
        r += ' ';
        append_hex_byte(r, b);
    }
    char id[48];
    std::snprintf(id, sizeof id, "I: %x %04x %04x", info.bus, info.vendor, info.product);
    const std::string name = one_line(info.name);
    for (const std::string& line : {"# " + name, std::string("# recorded by vergence"), r, "N: " + name,
                                    "P: " + one_line(info.phys), std::string(id)})
        if (auto s = out.out_.write(line); !s) return s.error();
    return out;
}

Status HidRecorderWriter::feature(std::span<const std::uint8_t> report) {
    std::string line = "# vergence feature: " + std::to_string(report.size());
    for (std::uint8_t b : report) {
        line += ' ';
        append_hex_byte(line, b);
    }
    return out_.write(line);
}

Status HidRecorderWriter::event(Duration t, std::span<const std::uint8_t> data) {
    return out_.write("E: " + format_hid_event(t, data));
}

}  // namespace vergence::devices::record
