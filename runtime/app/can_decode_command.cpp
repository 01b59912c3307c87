// `vergence can-decode --dbc FILE [--log FILE | --iface NAME] [--json]`. Text: the candump
// fields of each frame, then " :: Message(Signal: value unit, ...)" with enumerated values by
// their label, as cantools' single-line decode prints them. JSON: one object per line with
// exactly the fields of docs/FORMATS.md.
#include <charconv>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "base/clock.h"
#include "devices/can/dbc.h"
#include "devices/can/dbc_codec.h"
#include "devices/can/socketcan.h"
#include "devices/record/candump.h"
#include "devices/record/text_lines.h"
#include "runtime/app/can_decode.h"
#include "runtime/app/options.h"

namespace vergence::app {
namespace {

namespace can = devices::can;
using devices::CanFrame;
using json = nlohmann::ordered_json;  // the fields in the documented order

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Integers where the signal's scaling keeps them integers (cantools returns Python ints
// there); otherwise the shortest decimal that reads back as the same double.
bool integral_signal(const can::Signal& s) {
    return s.type == can::ValueType::integer && s.factor == std::floor(s.factor) && s.offset == std::floor(s.offset);
}

std::string number_text(const can::DecodedSignal& d) {
    char buf[40];
    if (integral_signal(*d.signal)) {
        std::snprintf(buf, sizeof buf, "%.0f", d.value);
        return buf;
    }
    const auto r = std::to_chars(buf, buf + sizeof buf, d.value);  // shortest round trip, as Python's repr
    *r.ptr = '\0';
    std::string s = buf;
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // a float stays a float, as Python prints it
    return s;
}

std::string timestamp(std::int64_t ns) {
    char buf[40];
    const std::int64_t sec = ns / kNanosPerSecond, usec = (ns % kNanosPerSecond) / 1000;
    std::snprintf(buf, sizeof buf, "(%lld.%06lld)", static_cast<long long>(sec), static_cast<long long>(usec));
    return buf;
}

std::string hex(const CanFrame& f) {
    static const char* const kDigits = "0123456789abcdef";
    std::string s;
    for (std::uint8_t b : f.bytes()) {
        s += kDigits[b >> 4];
        s += kDigits[b & 15];
    }
    return s;
}

void print_frame(const can::Database* db, std::int64_t t_ns, const std::string& iface, const CanFrame& f, bool as_json) {
    std::optional<can::DecodedMessage> d;
    if (db) d = can::decode_frame(*db, f);
    if (as_json) {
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
        json signals = json::object(), labels = json::object();
        if (d)
            for (const can::DecodedSignal& s : d->signals) {
                if (integral_signal(*s.signal))
                    signals[s.signal->name] = static_cast<std::int64_t>(s.value);
                else
                    signals[s.signal->name] = s.value;
                if (s.label) labels[s.signal->name] = *s.label;
            }
        j["signals"] = std::move(signals);
        j["labels"] = std::move(labels);
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::string line = timestamp(t_ns) + " " + iface + " " + devices::record::format_can_frame(f);
    if (d) {
        line += " :: " + d->message->name + "(";
        bool first = true;
        for (const can::DecodedSignal& s : d->signals) {
            line += (first ? "" : ", ") + s.signal->name + ": " + (s.label ? "'" + *s.label + "'" : number_text(s));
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

int decode_log(const can::Database* db, const CanDecodeOptions& o) {
    Result<std::string> text = std::string();
    std::string origin = o.log;
    if (o.log == "-" || o.log.empty()) {
        text = std::string(std::istreambuf_iterator<char>(std::cin), {});
        origin = "standard input";
    } else {
        text = devices::record::read_file(o.log);
    }
    if (!text) return fail(text.error().message);
    auto log = devices::record::parse_candump(*text, origin);
    if (!log) return fail(log.error().message);
    for (const std::string& w : log->warnings) std::fprintf(stderr, "vergence: can-decode: %s\n", w.c_str());
    for (const auto& e : log->entries) print_frame(db, e.t, e.interface, e.frame, o.json);
    return 0;
}

int decode_live(const can::Database* db, const CanDecodeOptions& o) {
    SteadyClock clock;
    can::SocketCanOptions so;
    so.receive_own = true;  // frames this machine sends are on the bus too (candump shows them)
    auto t = can::SocketCanTransport::open(o.iface, clock, so);
    if (!t) return fail(t.error().message);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // a line per frame as it comes, even into a pipe
    long long n = 0;
    while (!g_stop && (o.count < 0 || n < o.count)) {
        auto f = (*t)->read(100 * kNanosPerMilli);
        if (!f) return fail(f.error().message);
        if (!*f) continue;
        print_frame(db, (*f)->kernel_ns, o.iface, **f, o.json);
        ++n;
    }
    return 0;
}

}  // namespace

int run_can_decode(const CanDecodeOptions& o) {
    if (!o.log.empty() && !o.iface.empty()) return fail("can-decode: give --log or --iface, not both");
    std::optional<can::Database> db;
    if (!o.dbc.empty()) {
        auto r = can::read_dbc(o.dbc);
        if (!r) return fail(r.error().message);
        for (const std::string& w : r->warnings) std::fprintf(stderr, "vergence: can-decode: %s\n", w.c_str());
        db = std::move(*r);
    }
    if (o.count == 0) return 0;
    return o.iface.empty() ? decode_log(db ? &*db : nullptr, o) : decode_live(db ? &*db : nullptr, o);
}

}  // namespace vergence::app
