#include "devices/record/candump.h"

#include <charconv>
#include <cstdio>

namespace vergence::devices::record {
namespace {

constexpr std::uint32_t kEffFlag = 0x80000000u, kRtrFlag = 0x40000000u, kErrFlag = 0x20000000u;

int hexval(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

// Data bytes: pairs of hex digits, optionally separated by single dots.
Result<std::size_t> parse_data(std::string_view s, std::uint8_t* out, std::size_t max) {
    std::size_t n = 0, i = 0;
    while (i < s.size()) {
        if (s[i] == '.') {
            ++i;
            continue;
        }
        if (i + 1 >= s.size() || hexval(s[i]) < 0 || hexval(s[i + 1]) < 0)
            return Error{"'" + std::string(s) + "' holds something that is not a pair of hex digits"};
        if (n == max) return Error{"more than " + std::to_string(max) + " data bytes"};
        out[n++] = static_cast<std::uint8_t>(hexval(s[i]) << 4 | hexval(s[i + 1]));
        i += 2;
    }
    return n;
}

}  // namespace

std::string format_can_frame(const CanFrame& f) {
    char id[16];
    if (f.error) std::snprintf(id, sizeof id, "%08X", (f.id & 0x1FFFFFFFu) | kErrFlag);
    else if (f.extended) std::snprintf(id, sizeof id, "%08X", f.id & 0x1FFFFFFFu);
    else std::snprintf(id, sizeof id, "%03X", f.id & 0x7FFu);
    std::string out = id;
    if (f.fd) {
        out += "##";
        out += "0123456789ABCDEF"[(f.brs ? 1 : 0) | (f.esi ? 2 : 0)];
    } else {
        out += '#';
        if (f.rtr) {
            out += 'R';
            if (f.len) out += "0123456789ABCDEF"[f.len & 0xF];
            return out;
        }
    }
    for (std::size_t i = 0; i < f.len; ++i) append_hex_byte(out, f.data[i], true);
    return out;
}

Result<CanFrame> parse_can_frame(std::string_view s) {
    CanFrame f;
    const auto hash = s.find('#');
    if (hash == std::string_view::npos) return Error{"'" + std::string(s) + "' has no '#' between id and data"};
    const std::string_view id = s.substr(0, hash);
    std::uint32_t v = 0;
    if (!parse_hex(id, v) || (id.size() != 3 && id.size() != 8))
        return Error{"the id '" + std::string(id) + "' is neither 3 hex digits (11-bit) nor 8 (29-bit)"};
    if (id.size() == 3) {
        if (v > 0x7FF) return Error{"the 11-bit id " + std::string(id) + " is above 7FF"};
        f.id = v;
    } else {
        f.error = v & kErrFlag;
        f.extended = !f.error;
        f.id = v & 0x1FFFFFFFu;
        if (v & (kEffFlag | kRtrFlag)) return Error{"the id " + std::string(id) + " has EFF/RTR flag bits set"};
    }
    std::string_view rest = s.substr(hash + 1);
    if (!rest.empty() && rest[0] == '#') {  // CAN FD
        if (f.error) return Error{"an error frame cannot be CAN FD"};
        f.fd = true;
        if (rest.size() < 2 || hexval(rest[1]) < 0) return Error{"CAN FD frame without its flags digit after '##'"};
        const int flags = hexval(rest[1]);
        f.brs = flags & 1;
        f.esi = flags & 2;
        auto n = parse_data(rest.substr(2), f.data.data(), 64);
        if (!n) return n.error();
        if (!valid_fd_length(*n)) return Error{std::to_string(*n) + " bytes is not a CAN FD length"};
        f.len = static_cast<std::uint8_t>(*n);
        return f;
    }
    if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
        f.rtr = true;
        if (rest.size() == 2 && rest[1] >= '0' && rest[1] <= '8') f.len = static_cast<std::uint8_t>(rest[1] - '0');
        else if (rest.size() != 1) return Error{"a remote frame is 'R' or 'R' and a length 0..8"};
        return f;
    }
    // Classic data; a trailing "_D" gives a raw DLC 9..F (len8_dlc), which we accept and drop.
    const auto underscore = rest.find('_');
    if (underscore != std::string_view::npos) rest = rest.substr(0, underscore);
    auto n = parse_data(rest, f.data.data(), 8);
    if (!n) return n.error();
    f.len = static_cast<std::uint8_t>(*n);
    return f;
}

Result<CanLog> parse_candump(std::string_view text, const std::string& origin) {
    CanLog log;
    for (const Line& line : split_lines(text)) {
        std::string_view l = line.text;
        while (!l.empty() && (l.back() == ' ' || l.back() == '\t')) l.remove_suffix(1);
        if (l.empty() || l.front() == '#') continue;
        auto fail = [&](const std::string& why) -> Result<CanLog> {
            if (line.unterminated) {
                log.warnings.push_back(where(origin, line.number) + why + " (the last line is cut short; it was dropped)");
                return std::move(log);
            }
            return Error{where(origin, line.number) + why};
        };
        if (l.front() != '(') return fail("expected '(<seconds>) <interface> <frame>'");
        const auto close = l.find(')');
        if (close == std::string_view::npos) return fail("the timestamp has no closing ')'");
        const std::string_view ts = l.substr(1, close - 1);
        const auto dot = ts.find('.');
        std::int64_t sec = 0, frac = 0;
        bool ok = dot != std::string_view::npos && (ts.size() - dot - 1 == 6 || ts.size() - dot - 1 == 9);
        const std::size_t digits = ok ? ts.size() - dot - 1 : 0;
        if (ok) {
            auto [p1, e1] = std::from_chars(ts.data(), ts.data() + dot, sec);
            auto [p2, e2] = std::from_chars(ts.data() + dot + 1, ts.data() + ts.size(), frac);
            ok = e1 == std::errc() && p1 == ts.data() + dot && e2 == std::errc() && p2 == ts.data() + ts.size();
        }
        if (!ok) return fail("the timestamp '" + std::string(ts) + "' is not <seconds>.<6 or 9 digits>");
        // Nanoseconds in 64 bits reach the year 2262; beyond is not a time (found by fuzzing).
        if (sec < 0 || sec > 9'000'000'000) return fail("the timestamp '" + std::string(ts) + "' is out of range");
        CanLogEntry e;
        e.t = sec * kNanosPerSecond + (digits == 6 ? frac * 1000 : frac);
        std::string_view rest = l.substr(close + 1);
        while (!rest.empty() && rest.front() == ' ') rest.remove_prefix(1);
        const auto sp = rest.find(' ');
        if (sp == std::string_view::npos) return fail("expected an interface name and a frame after the timestamp");
        e.interface = std::string(rest.substr(0, sp));
        std::string_view frame = rest.substr(sp + 1);
        while (!frame.empty() && frame.front() == ' ') frame.remove_prefix(1);
        // candump -l may add a direction flag after the frame (" R" / " T"): ignore it.
        const auto sp2 = frame.find(' ');
        if (sp2 != std::string_view::npos) frame = frame.substr(0, sp2);
        auto f = parse_can_frame(frame);
        if (!f) return fail(f.error().message);
        e.frame = *f;
        if (!log.entries.empty() && e.t < log.entries.back().t) return fail("time goes backwards");
        log.entries.push_back(std::move(e));
    }
    return log;
}

Result<CanLog> read_candump(const std::string& path) {
    auto text = read_file(path);
    if (!text) return text.error();
    return parse_candump(*text, path);
}

Result<CandumpWriter> CandumpWriter::create(const std::string& path) {
    auto w = LineWriter::create(path);
    if (!w) return w.error();
    return CandumpWriter(std::move(*w));
}

Status CandumpWriter::write(Duration t, const std::string& interface, const CanFrame& f) {
    char ts[40];
    std::snprintf(ts, sizeof ts, "(%010lld.%06lld) ", static_cast<long long>(t / kNanosPerSecond),
                  static_cast<long long>(t % kNanosPerSecond / 1000));
    return out_.write(ts + interface + " " + format_can_frame(f));
}

}  // namespace vergence::devices::record
