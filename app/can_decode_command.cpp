// `vergence can-decode --dbc FILE [--log FILE | --iface NAME] [--json]`. Text: the candump
// fields of each frame, then " :: Message(Signal: value unit, ...)" with enumerated values by
// their label, as cantools' single-line decode prints them. JSON: one object per line with
// exactly the fields of docs/FORMATS.md.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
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
#include "base/clock.h"
#include "base/input_file.h"
#include "base/stop_request.h"
#include "base/text_lines.h"
#include "devices/can/dbc.h"
#include "devices/can/dbc_codec.h"
#include "devices/can/socketcan.h"
#include "devices/record/candump.h"

namespace vergence::app {

using namespace vergence::application;
namespace {

// The paths and interface as typed (absent when not given), checked by run_can_decode: an
// empty one is an error.
struct CanDecodeOptions {
    std::optional<std::string> dbc;  // optional: without it, the frames only
    std::optional<std::string> log;  // a candump -l log, "-" for standard input (the default)
    std::optional<std::string> iface;  // or a live SocketCAN interface
    bool json = false;
    long long count = -1;  // stop after this many frames (-1: the whole log; live, until interrupted)
};

namespace can = devices::can;
using devices::CanFrame;
using json = nlohmann::ordered_json;  // the fields in the documented order

std::string timestamp(std::int64_t ns) {
    char buf[40];
    const std::int64_t sec = ns / kNanosPerSecond, usec = (ns % kNanosPerSecond) / 1000;
    std::snprintf(buf, sizeof buf, "(%lld.%06lld)", static_cast<long long>(sec), static_cast<long long>(usec));
    return buf;
}

std::string hex(const CanFrame& f) {
    std::string s;
    for (std::uint8_t b : f.bytes()) append_hex_byte(s, b);
    return s;
}

// A signal's value as a JSON number: cantools' exact integer, or the double (Python's repr is
// JSON's number syntax); NaN and the infinities, which JSON has no numbers for, as null.
std::string json_value(const can::DecodedSignal& s) {
    if (!can::integer_scaling(*s.signal) && !std::isfinite(s.value)) return "null";
    return can::physical_text(*s.signal, s.bits);
}

// Text from outside (an interface name in a log) may not be UTF-8: its bad bytes become
// U+FFFD rather than an exception (DBC strings are UTF-8 already, dbc.h).
std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string json_line(const can::DecodedMessage* d, std::int64_t t_ns, const std::string& iface, const CanFrame& f) {
    json j;
    // Whole seconds and the fraction apart: nanoseconds since 1970 do not fit a double's 53 bits.
    j["t"] = static_cast<double>(t_ns / kNanosPerSecond) + static_cast<double>(t_ns % kNanosPerSecond) / 1e9;
    j["iface"] = iface;
    j["id"] = f.id;
    j["extended"] = f.extended;
    j["rtr"] = f.rtr;
    j["fd"] = f.fd;
    j["brs"] = f.brs;
    j["esi"] = f.esi;
    j["error"] = f.error;
    j["len"] = f.len;
    j["data"] = hex(f);
    j["message"] = d ? json(d->message->name) : json(nullptr);
    // Signals are written by hand: their integers may pass 64 bits (nlohmann's widest).
    std::string line = dump(j);
    line.pop_back();  // the closing brace
    std::string signals, labels;
    if (d)
        for (const can::DecodedSignal& s : d->signals) {
            const std::string key = dump(json(s.signal->name));
            signals += (signals.empty() ? "" : ",") + key + ":" + json_value(s);
            if (s.label) labels += (labels.empty() ? "" : ",") + key + ":" + dump(json(*s.label));
        }
    return line + ",\"signals\":{" + signals + "},\"labels\":{" + labels + "}}";
}

void print_frame(const can::Database* db, std::int64_t t_ns, const std::string& iface, const CanFrame& f,
                 bool as_json) {
    std::optional<can::DecodedMessage> d;
    if (db) d = can::decode_frame(*db, f);
    if (as_json) {
        std::printf("%s\n", json_line(d ? &*d : nullptr, t_ns, iface, f).c_str());
        return;
    }
    std::string line = timestamp(t_ns) + " " + iface + " " + devices::record::format_can_frame(f);
    if (d) {
        line += " :: " + d->message->name + "(";
        bool first = true;
        for (const can::DecodedSignal& s : d->signals) {
            line += (first ? "" : ", ") + s.signal->name + ": " +
                    (s.label ? "'" + *s.label + "'" : can::physical_text(*s.signal, s.bits));
            if (!s.signal->unit.empty()) line += " " + s.signal->unit;
            first = false;
        }
        line += ")";
    } else if (f.error) {
        std::string what;
        for (const std::string& c : devices::describe_error_frame(f).conditions) what += (what.empty() ? "" : ", ") + c;
        line += " :: error frame: " + what;
    }
    std::printf("%s\n", line.c_str());
}

// Standard input as text: refused when it is a directory (a shell's `< DIR` opens one), and
// when a read fails part way.
Result<std::string> read_standard_input() {
    struct stat st {};
    if (::fstat(0, &st) == 0 && S_ISDIR(st.st_mode))
        return Error{
            "can-decode: standard input is a directory: give a candump -l log with --log FILE or on standard input"};
    std::string text(std::istreambuf_iterator<char>(std::cin), {});
    if (std::cin.bad()) return Error{"can-decode: standard input could not be read to its end"};
    return text;
}

int decode_log(const can::Database* db, const CanDecodeOptions& o, std::uint64_t count) {
    const bool from_stdin = !o.log || *o.log == "-";
    auto text = from_stdin ? read_standard_input() : read_input_file(*o.log);
    if (!text) return fail(text.error().message);
    auto log = devices::record::parse_candump(*text, from_stdin ? "standard input" : *o.log);
    if (!log) return fail(log.error().message);
    for (const std::string& w : log->warnings) std::fprintf(stderr, "vergence: can-decode: %s\n", w.c_str());
    std::uint64_t n = 0;
    for (const auto& e : log->entries) {
        if (n++ == count) break;
        print_frame(db, e.t, e.interface, e.frame, o.json);
    }
    return 0;
}

int decode_live(const can::Database* db, const CanDecodeOptions& o, std::uint64_t count) {
    SteadyClock clock;
    can::SocketCanOptions so;
    so.receive_own = true;  // frames this machine sends are on the bus too (candump shows them)
    auto t = can::SocketCanTransport::open(*o.iface, clock, so);
    if (!t) return fail("can-decode: --iface " + *o.iface + ": " + t.error().message);
    install_stop_handlers();
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // a line per frame as it comes, even into a pipe
    std::uint64_t n = 0;
    while (!stop_requested() && n < count) {
        auto f = (*t)->read(100 * kNanosPerMilli);
        if (!f) return fail(f.error().message);
        if (!*f) continue;
        print_frame(db, (*f)->kernel_ns, *o.iface, **f, o.json);
        ++n;
    }
    return 0;
}

int run_can_decode(const CanDecodeOptions& o) {
    if (o.log && o.iface) return fail("can-decode: give --log or --iface, not both");
    if (o.dbc && o.dbc->empty()) return fail("can-decode: --dbc names no file: give the DBC file's path");
    if (o.log && o.log->empty())
        return fail("can-decode: --log names no file: give a candump -l log's path, or - for standard input");
    if (o.iface && !can::valid_interface_name(*o.iface))
        return fail("can-decode: --iface '" + *o.iface + "' is not an interface name (" + can::kInterfaceNameRule +
                    "; `ip link show` lists them)");
    if (o.count < -1)
        return fail("can-decode: --count " + std::to_string(o.count) + ": expected a number of frames, 0 or more");
    const std::uint64_t count = o.count < 0 ? ~0ull : static_cast<std::uint64_t>(o.count);
    std::optional<can::Database> db;
    if (o.dbc) {
        auto r = can::read_dbc(*o.dbc);
        if (!r) return fail(r.error().message);
        for (const std::string& w : r->warnings) std::fprintf(stderr, "vergence: can-decode: %s\n", w.c_str());
        db = std::move(*r);
    }
    if (count == 0) return 0;
    return o.iface ? decode_live(db ? &*db : nullptr, o, count) : decode_log(db ? &*db : nullptr, o, count);
}

}  // namespace

Command add_can_decode_command(CLI::App& cli) {
    auto s = std::make_shared<TypedOptions<CanDecodeOptions>>();
    CanDecodeOptions& can_decode = s->options;
    auto* cd =
        cli.add_subcommand("can-decode", "Decode CAN frames from a candump log or a live interface through a DBC");
    cd->add_option("--dbc", can_decode.dbc,
                   "The DBC file that says what the frames mean (without it: the frames only)");
    auto* cd_log = cd->add_option("--log", can_decode.log, "A candump -l log (- for standard input; the default)");
    cd->add_option("--iface", can_decode.iface, "A live SocketCAN interface (vcan0, can0)")->excludes(cd_log);
    cd->add_flag("--json", can_decode.json, "One JSON object per frame (docs/FORMATS.md)");
    s->numbers.whole(*cd, "--count", can_decode.count, 0, std::numeric_limits<long long>::max(),
                     "Stop after this many frames (of a log or live)");
    return {cd, run_after_numbers(s, run_can_decode)};
}

}  // namespace vergence::app
