// `vergence hid-decode [--json] [--events] SOURCE`: a report descriptor from a binary file, a
// file of hex bytes, a hid-recorder file, standard input or a hidraw node, printed item by
// item and as report layouts (text), or as the layout JSON of docs/FORMATS.md.
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "application/cli_flags.h"
#include "application/options.h"
#include "base/input_file.h"
#include "base/stop_request.h"
#include "base/text_lines.h"
#include "devices/hid/descriptor_file.h"
#include "devices/hid/descriptor_text.h"
#include "devices/hid/hidraw_node.h"
#include "devices/hid/report_decoder.h"
#include "devices/hid/report_fields.h"
#include "devices/record/hid_recorder.h"

namespace vergence::app {

using namespace vergence::application;
namespace {

struct HidDecodeOptions {
    std::string source;  // a file (binary, hex or hid-recorder), "-" for stdin, or /dev/hidrawN
    bool json = false;
    bool events = false;  // decode the recording's E: lines too (or a hidraw node's reports as they come)
    std::optional<int> device;  // which D: device of a recording with several (only for recordings)
};

namespace hid = devices::hid;
namespace record = devices::record;

struct Input {
    std::vector<std::uint8_t> descriptor;
    std::string name;  // the device's, when the source says
    std::vector<record::HidEvent> events;  // hid-recorder E: lines
    bool recording = false;
    int hidraw_fd = -1;  // a hidraw node, kept open for --events
};

bool has_recorder_line(std::string_view text) {
    for (const Line& line : split_lines(text))
        if (line.text.starts_with("R: ")) return true;
    return false;
}

// "D: 0 and D: 1" for a message.
std::string device_numbers(const record::HidRecording& rec) {
    std::string out;
    for (std::size_t i = 0; i < rec.devices.size(); ++i) {
        if (i) out += i + 1 == rec.devices.size() ? " and " : ", ";
        out += "D: " + std::to_string(rec.devices[i].index);
    }
    return out;
}

Result<Input> from_bytes(std::string bytes, const std::string& origin, std::optional<int> device) {
    Input in;
    if (hid::is_text(bytes) && has_recorder_line(bytes)) {
        auto rec = record::parse_hid_recording(bytes, origin);
        if (!rec) return rec.error();
        for (const std::string& w : rec->warnings) std::fprintf(stderr, "vergence: hid-decode: %s\n", w.c_str());
        record::HidRecordedDevice* d = device ? rec->find(*device) : &rec->devices.front();
        if (!d)
            return Error{"--device " + std::to_string(*device) + ": " + origin + " holds " + device_numbers(*rec) +
                         "; give one of those numbers"};
        if (rec->devices.size() > 1 && !device)
            std::fprintf(stderr, "vergence: hid-decode: %s holds %s; decoding D: %d (choose with --device)\n",
                         origin.c_str(), device_numbers(*rec).c_str(), d->index);
        in.descriptor = std::move(d->descriptor);
        in.name = d->info.name;
        in.events = std::move(d->events);
        in.recording = true;
        return in;
    }
    auto hex = hid::parse_hex_text(bytes, origin);
    if (!hex) return hex.error();
    if (*hex) in.descriptor = std::move(**hex);
    else in.descriptor.assign(bytes.begin(), bytes.end());
    return in;
}

Result<Input> open_source(const std::string& source, std::optional<int> device) {
    if (source == "-") {
        // A directory on standard input reads as nothing; say what it is instead.
        struct stat in {};
        if (::fstat(STDIN_FILENO, &in) == 0 && S_ISDIR(in.st_mode))
            return Error{"standard input is a directory; give hid-decode a descriptor file or pipe one in"};
        std::string bytes{std::istreambuf_iterator<char>(std::cin), {}};
        return from_bytes(std::move(bytes), "standard input", device);
    }
    struct stat st {};
    if (::stat(source.c_str(), &st) == 0 && S_ISCHR(st.st_mode)) {
        // Only a hidraw node is opened, read-only and without blocking (hidraw_node.h): a
        // serial port, a tty or /dev/watchdog named by mistake is refused unopened.
        auto opened = hid::open_hidraw(source, hid::HidrawAccess::read);
        if (!opened)
            return Error{opened.error().message +
                         "; hid-decode reads a descriptor file, a hid-recorder file, - or "
                         "a /dev/hidrawN node"};
        const int fd = *opened;
        auto node = hid::query_hidraw_fd(fd, source);
        if (!node) {
            ::close(fd);
            return Error{node.error().message +
                         "; hid-decode reads a descriptor file, a hid-recorder file, - or "
                         "a /dev/hidrawN node"};
        }
        Input in;
        in.descriptor = std::move(node->descriptor);
        in.name = node->info.name;
        in.hidraw_fd = fd;
        return in;
    }
    auto bytes = read_input_file(source);
    if (!bytes) return bytes.error();
    return from_bytes(std::move(*bytes), source, device);
}

// The layout JSON of docs/FORMATS.md. A field's `collections` are the usages of the
// collections around it, outermost first; the parser's nesting limit keeps that linear.
nlohmann::json layout_json(const hid::Descriptor& d) {
    auto collection_path = [&d](int innermost) {
        std::vector<std::uint32_t> path;
        for (int c = innermost; c >= 0; c = d.collections[static_cast<std::size_t>(c)].parent)
            path.push_back(d.collections[static_cast<std::size_t>(c)].usage);
        return std::vector<std::uint32_t>(path.rbegin(), path.rend());
    };
    nlohmann::json reports = nlohmann::json::array();
    for (hid::ReportType type : {hid::ReportType::input, hid::ReportType::output, hid::ReportType::feature}) {
        for (const hid::Report& r : d.reports) {
            if (r.type != type) continue;
            nlohmann::json fields = nlohmann::json::array();
            for (const hid::Field& f : r.fields) {
                fields.push_back({{"start_bit", f.start_bit},
                                  {"size", f.size},
                                  {"count", f.count},
                                  {"usages", f.usages},
                                  {"usage_min", f.usage_min ? nlohmann::json(*f.usage_min) : nlohmann::json(nullptr)},
                                  {"usage_max", f.usage_max ? nlohmann::json(*f.usage_max) : nlohmann::json(nullptr)},
                                  {"logical_min", f.logical_min},
                                  {"logical_max", f.logical_max},
                                  {"physical_min", f.physical_min},
                                  {"physical_max", f.physical_max},
                                  {"unit", f.unit},
                                  {"unit_exponent", f.unit_exponent},
                                  {"constant", f.constant()},
                                  {"variable", f.variable()},
                                  {"relative", (f.flags & hid::kRelative) != 0},
                                  {"null_state", (f.flags & hid::kNullState) != 0},
                                  {"collections", collection_path(f.collection)}});
            }
            reports.push_back({{"type", std::string(hid::report_type_name(r.type))},
                               {"id", r.id},
                               {"size_bits", r.size_bits},
                               {"fields", fields}});
        }
    }
    return {{"reports", reports}};
}

// One decoded report as JSON: its ID and, per field of its layout, the values (variable
// fields) or the active usages (array fields).
nlohmann::json event_json(const hid::ReportDecoder& decoder, std::span<const std::uint8_t> data,
                          std::vector<std::int64_t>& values) {
    nlohmann::json e = {{"size", data.size()}};
    const auto* r = decoder.decode(data, values);
    if (!r) {
        e["id"] = data.empty() ? nlohmann::json(nullptr) : nlohmann::json(data[0]);
        e["error"] = "report ID not in the descriptor";
        return e;
    }
    e["id"] = r->report->id;
    nlohmann::json fields = nlohmann::json::array();
    for (const auto& slot : r->fields) {
        const hid::Field& f = *slot.field;
        if (f.variable() || f.constant()) {
            fields.push_back({{"values", std::vector<std::int64_t>(values.begin() + slot.first,
                                                                   values.begin() + slot.first + f.count)}});
        } else {
            std::vector<std::uint32_t> active;
            for (std::uint32_t i = 0; i < f.count; ++i)
                if (const std::uint32_t u = hid::array_usage(f, values[slot.first + i])) active.push_back(u);
            fields.push_back({{"active", active}});
        }
    }
    e["fields"] = fields;
    return e;
}

// The descriptor's report layouts as JSON, and a recording's events with --events; one line
// when reports follow it from a node (`stream`).
void print_json(const Input& in, const hid::Descriptor& desc, const hid::ReportDecoder& decoder, bool events,
                bool stream) {
    std::vector<std::int64_t> values(decoder.max_values());
    nlohmann::json j = layout_json(desc);
    if (events && in.recording) {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& ev : in.events) {
            nlohmann::json e = event_json(decoder, ev.data, values);
            e["time"] = static_cast<double>(ev.t) * 1e-9;
            list.push_back(std::move(e));
        }
        j["events"] = list;
    }
    std::printf("%s\n", stream ? j.dump().c_str() : j.dump(2).c_str());
}

// The items, the R: line and the layouts, and a recording's events each with its decoding.
void print_text(const Input& in, const hid::Descriptor& desc, const hid::ReportDecoder& decoder, bool events) {
    if (!in.name.empty()) std::printf("# %s\n", in.name.c_str());
    std::printf("%s", hid::dump_items(desc).c_str());
    std::string r = "R: " + std::to_string(in.descriptor.size());
    for (std::uint8_t b : in.descriptor) {
        r += ' ';
        append_hex_byte(r, b);
    }
    std::printf("%s\n%s", r.c_str(), hid::dump_layout(desc).c_str());
    if (events && in.recording) {
        for (const auto& ev : in.events) {
            std::printf("# %s\nE: %s\n", hid::describe_report(decoder, ev.data).c_str(),
                        record::format_hid_event(ev.t, ev.data).c_str());
        }
    }
}

// A hidraw node with --events: decode reports as they come, until interrupted or gone; the
// exit status.
int stream_reports(int fd, const hid::ReportDecoder& decoder, const HidDecodeOptions& o) {
    std::vector<std::int64_t> values(decoder.max_values());
    install_stop_handlers();
    std::vector<std::uint8_t> buf(16384);
    int status = 0;
    while (!stop_requested()) {
        pollfd p{fd, POLLIN, 0};
        const int n = ::poll(&p, 1, 200);
        if (n < 0 && errno == EINTR) continue;
        if (n == 0) continue;
        const ssize_t got = ::read(fd, buf.data(), buf.size());
        if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (got <= 0) {
            std::fprintf(stderr, "vergence: hid-decode: %s: %s\n", o.source.c_str(),
                         got == 0 ? "end of input" : "the device is gone");
            status = got == 0 ? 0 : 1;
            break;
        }
        const std::span<const std::uint8_t> data(buf.data(), static_cast<std::size_t>(got));
        if (o.json) std::printf("%s\n", event_json(decoder, data, values).dump().c_str());
        else {
            std::string hex;
            for (std::uint8_t b : data) {
                hex += ' ';
                append_hex_byte(hex, b);
            }
            std::printf("# %s\n%zd%s\n", hid::describe_report(decoder, data).c_str(), got, hex.c_str());
        }
        std::fflush(stdout);
    }
    return status;
}

int run_hid_decode(const HidDecodeOptions& o) {
    if (o.device && *o.device < 0)
        return fail("hid-decode: --device " + std::to_string(*o.device) +
                    ": devices in a recording are numbered from 0 (its D: lines)");
    auto in = open_source(o.source, o.device);
    if (!in) return fail("hid-decode: " + in.error().message);
    // A descriptor file or a node is one device: --device 0, the default, names it.
    if (o.device && *o.device != 0 && !in->recording) {
        if (in->hidraw_fd >= 0) ::close(in->hidraw_fd);
        return fail("hid-decode: --device " + std::to_string(*o.device) + ": " + o.source +
                    " is not a hid-recorder file; --device picks one of a recording's D: devices");
    }
    const bool stream = in->hidraw_fd >= 0 && o.events;
    if (o.events && !in->recording && in->hidraw_fd < 0) {
        return fail("hid-decode: --events needs a hid-recorder file or a /dev/hidraw node; " + o.source +
                    " holds only a descriptor");
    }
    auto desc = hid::parse_report_descriptor(in->descriptor);
    if (!desc) {
        // The items up to the fault still help a person find it.
        if (!o.json) {
            if (auto items = hid::parse_items(in->descriptor); items) {
                hid::Descriptor partial;
                partial.items = std::move(*items);
                std::printf("%s", hid::dump_items(partial).c_str());
            }
        }
        if (in->hidraw_fd >= 0) ::close(in->hidraw_fd);
        return fail("hid-decode: " + o.source + ": " + desc.error().message);
    }
    for (const std::string& w : desc->warnings) std::fprintf(stderr, "vergence: hid-decode: warning: %s\n", w.c_str());
    const hid::ReportDecoder decoder(*desc, hid::ReportType::input);

    if (o.json) print_json(*in, *desc, decoder, o.events, stream);
    else print_text(*in, *desc, decoder, o.events);
    std::fflush(stdout);
    if (!stream) {
        if (in->hidraw_fd >= 0) ::close(in->hidraw_fd);
        return 0;
    }
    const int status = stream_reports(in->hidraw_fd, decoder, o);
    ::close(in->hidraw_fd);
    return status;
}

}  // namespace

Command add_hid_decode_command(CLI::App& cli) {
    auto s = std::make_shared<TypedOptions<HidDecodeOptions>>();
    HidDecodeOptions& hid_decode = s->options;
    auto* hd = cli.add_subcommand(
        "hid-decode", "Print a HID report descriptor item by item and its report layouts: hid-decode SOURCE");
    hd->add_option(
          "source", hid_decode.source,
          "A descriptor file (binary or hex bytes), a hid-recorder file, - for standard input, or /dev/hidrawN")
        ->required();
    hd->add_flag("--json", hid_decode.json, "Print the report layouts as JSON (docs/FORMATS.md)");
    hd->add_flag("--events", hid_decode.events,
                 "Decode the input reports too: a recording's E: lines, or a hidraw node's reports as they come");
    s->numbers.whole(*hd, "--device", hid_decode.device, 0, std::numeric_limits<int>::max(),
                     "Which device (its D: number) of a recording with several");
    return {hd, run_after_numbers(s, run_hid_decode)};
}

}  // namespace vergence::app
