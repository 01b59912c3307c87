#include "devices/record/candump.h"
#include "base/input_file.h"

#include <charconv>
#include <cstdio>

namespace vergence::devices::record {
namespace {

// The frame notation is can-utils' lib.c: parse_canframe() reads it, sprint_canframe() writes
// it. What parse_canframe reads past (characters after a complete frame, a remote length
// above 8, a raw DLC outside 9..F, bytes past the 8th or 64th, an 11-bit id above 7FF, the
// RTR flag with data or on CAN FD) is read as it reads it, and said in a warning
// (docs/FORMATS.md); what it refuses is an error saying what was expected.
constexpr std::uint32_t kEffFlag = 0x80000000u, kRtrFlag = 0x40000000u, kErrFlag = 0x20000000u;
constexpr std::uint8_t kFdBrs = 0x1, kFdEsi = 0x2, kFdFdf = 0x4, kFdFlag8 = 0x8;  // linux/can.h CANFD_*
constexpr const char* kForms =
    "expected <id>#<data> (123#DEADBEEF, 12345678#11.22), <id>#R<length> (a remote frame) or <id>##<flags><data> "
    "(CAN FD)";

std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

int hex_digit_at(std::string_view s, std::size_t i) {
    std::uint32_t v = 0;
    return i < s.size() && parse_hex(s.substr(i, 1), v) ? static_cast<int>(v) : -1;
}

// Data bytes from `pos`, as parse_canframe reads them: up to `max` pairs of hex digits, each
// optionally preceded by one '.'. Before the `max`th byte, anything but a byte or the end is
// refused, as parse_canframe refuses it; `pos` ends after the last byte.
Result<std::size_t> parse_data(std::string_view s, std::size_t& pos, std::uint8_t* out, std::size_t max) {
    std::size_t n = 0;
    for (; n < max; ++n) {
        if (pos < s.size() && s[pos] == '.') ++pos;
        if (pos == s.size()) break;
        if (hex_digit_at(s, pos) < 0)
            return Error{"unexpected " + quoted(s.substr(pos)) + " after " + std::to_string(n) + " data byte" +
                         (n == 1 ? "" : "s") + ": expected pairs of hex digits, optionally separated by '.'" +
                         (s[pos] == '_' ? " (a raw DLC, '_' and 9..F, follows only 8 bytes)" : "")};
        if (!parse_hex_byte(s.substr(pos, 2), out[n]))
            return Error{quoted(s.substr(pos)) + ": a data byte is two hex digits (the digits are odd in number)"};
        pos += 2;
    }
    return n;
}

// "_<raw DLC>" right after 8 bytes (lib.c CC_DLC_DELIM): 9..F, the DLCs above 8 that still
// mean 8 bytes in a classic frame. Returns how many characters it took (0 or 2).
std::size_t raw_dlc(std::string_view rest, std::uint8_t& len8_dlc) {
    if (rest.size() < 2 || rest[0] != '_' || hex_digit_at(rest, 1) < 9) return 0;
    len8_dlc = static_cast<std::uint8_t>(hex_digit_at(rest, 1));
    return 2;
}

char hex_upper(unsigned v) { return "0123456789ABCDEF"[v & 0xF]; }

// A log line's fields are separated by spaces or tabs, as the sscanf() of canplayer and
// log2long reads them.
bool blank(char c) { return c == ' ' || c == '\t'; }
std::string_view skip_blanks(std::string_view v) {
    while (!v.empty() && blank(v.front())) v.remove_prefix(1);
    return v;
}
std::size_t field_length(std::string_view v) {
    std::size_t i = 0;
    while (i < v.size() && !blank(v[i])) ++i;
    return i;
}

}  // namespace

std::string format_can_frame(const CanFrame& f) {
    // sprint_canframe: the id (error frames with CAN_ERR_FLAG, 8 digits; 29-bit ids 8 digits;
    // 11-bit ids 3), '#', then a remote frame's R and length, or '#' and the FD flags nibble
    // (with CANFD_FDF, as the kernel and parse_canframe set it), then the data in upper case,
    // and a classic 8-byte frame's raw DLC after '_'.
    char id[16];
    if (f.error) std::snprintf(id, sizeof id, "%08X", (f.id & 0x1FFFFFFFu) | kErrFlag);
    else if (f.extended) std::snprintf(id, sizeof id, "%08X", f.id & 0x1FFFFFFFu);
    else std::snprintf(id, sizeof id, "%03X", f.id & 0x7FFu);
    std::string out = id;
    out += '#';
    const bool raw_dlc = !f.fd && f.len == 8 && f.len8_dlc > 8 && f.len8_dlc <= 15;
    if (!f.fd && f.rtr) {
        out += 'R';
        if (f.len && f.len <= 8) out += hex_upper(f.len);
        if (raw_dlc) (out += '_') += hex_upper(f.len8_dlc);
        return out;
    }
    if (f.fd) {
        out += '#';
        out += hex_upper((f.brs ? kFdBrs : 0u) | (f.esi ? kFdEsi : 0u) | kFdFdf | (f.fd_flag8 ? kFdFlag8 : 0u));
    }
    const std::size_t len = std::min<std::size_t>(f.len, f.fd ? 64 : 8);
    for (std::size_t i = 0; i < len; ++i) append_hex_byte(out, f.data[i], true);
    if (raw_dlc) (out += '_') += hex_upper(f.len8_dlc);
    return out;
}

Result<CanFrame> parse_can_frame(std::string_view s, std::string* ignored) {
    CanFrame f;
    std::string note;  // what parse_canframe reads past, for the caller's warning
    auto ignore = [&](const std::string& what) { note += (note.empty() ? "" : "; ") + what; };
    auto done = [&]() -> Result<CanFrame> {
        if (ignored) *ignored = std::move(note);
        return f;
    };
    const auto hash = s.find('#');
    if (hash == std::string_view::npos) return Error{quoted(s) + " has no '#' between id and data: " + kForms};
    const std::string_view id = s.substr(0, hash);
    std::uint32_t v = 0;
    if (!parse_hex(id, v) || (id.size() != 3 && id.size() != 8))
        return Error{"the id " + quoted(id) +
                     " is neither 3 hex digits (an 11-bit id, 000 to 7FF) nor 8 (a 29-bit id, or an error frame's "
                     "class with 20000000 set)" +
                     (id.size() == 5 ? "; 5 digits are a CAN XL frame, which Vergence does not read" : "")};
    if (id.size() == 3) {
        // parse_canframe keeps all 12 bits without CAN_EFF_FLAG; what goes out and what
        // sprint_canframe and log2long show are the low 11 (CAN_SFF_MASK).
        f.id = v & 0x7FFu;
        if (v > 0x7FF) {
            char low[8];
            std::snprintf(low, sizeof low, "%03X", f.id);
            ignore("the 11-bit id " + std::string(id) + " is above 7FF: read as " + low +
                   ", its low 11 bits (a 29-bit id is written with 8 digits: 00000" + std::string(id) + ")");
        }
    } else {
        // The 8 digits are struct can_frame's can_id: CAN_EFF_FLAG is implied, CAN_RTR_FLAG
        // makes a remote frame, CAN_ERR_FLAG an error frame (whose class is the low 29 bits).
        f.error = (v & kErrFlag) != 0;
        f.extended = !f.error;
        f.rtr = (v & kRtrFlag) != 0;
        f.id = v & 0x1FFFFFFFu;
    }
    const std::string_view rest = s.substr(hash + 1);
    if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
        // R, R<length 0..8>, R8_<raw DLC 9..F>; parse_canframe reads no further.
        f.rtr = true;
        const std::string_view after = rest.substr(1);
        const int len = hex_digit_at(after, 0);
        std::size_t used = 0;
        if (len >= 0 && len <= 8) {
            f.len = static_cast<std::uint8_t>(len);
            used = 1 + (len == 8 ? raw_dlc(after.substr(1), f.len8_dlc) : 0);
        }
        if (used < after.size())
            ignore(quoted(after.substr(used)) + " after " + quoted(rest.substr(0, 1 + used)) +
                   " (a remote frame is R, R and a length 0..8, or R8_ and a raw DLC 9..F)");
        return done();
    }
    std::size_t pos = 0, max = 8;
    if (!rest.empty() && rest[0] == '#') {  // CAN FD: '##', the flags nibble, up to 64 bytes
        if (f.rtr) {
            ignore("the RTR flag (40000000) of the id: CAN FD has no remote frames");
            f.rtr = false;
        }
        f.fd = true;
        const int flags = hex_digit_at(rest, 1);
        if (flags < 0)
            return Error{"CAN FD frame without its flags digit after '##': expected 0..F (1 BRS, 2 ESI, 4 FD)"};
        f.brs = flags & kFdBrs;
        f.esi = flags & kFdEsi;
        f.fd_flag8 = flags & kFdFlag8;
        pos = 2;
        max = 64;
    }
    auto n = parse_data(rest, pos, f.data.data(), max);
    if (!n) return n.error();
    f.len = static_cast<std::uint8_t>(*n);
    if (!f.fd && *n == 8) pos += raw_dlc(rest.substr(pos), f.len8_dlc);
    // Past a full frame parse_canframe reads nothing more; a lone '.' after the last byte is
    // part of the notation.
    if (pos < rest.size() && rest.substr(pos) != ".")
        ignore(quoted(rest.substr(pos)) + " after " + std::to_string(*n) + " data bytes (a " +
               (f.fd ? "CAN FD frame holds 64" : "classic frame holds 8, then '_' and a raw DLC 9..F") + ")");
    if (f.rtr && f.len) {
        ignore("the data of an id with the RTR flag (40000000): a remote frame of length " + std::to_string(f.len) +
               " (written <id>#R" + std::to_string(f.len) + ")");
        f.data.fill(0);
    }
    return done();
}

Result<CanLog> parse_candump(std::string_view text, const std::string& origin, bool recorded) {
    CanLog log;
    std::string first_ignored;  // the first line parse_canframe reads past a part of, and how many
    std::size_t ignored_lines = 0;
    auto finish = [&]() -> Result<CanLog> {
        if (ignored_lines)
            log.warnings.push_back(first_ignored + ", as can-utils' parse_canframe reads it" +
                                   (ignored_lines > 1 ? " (and " + std::to_string(ignored_lines - 1) + " more line" +
                                                            (ignored_lines > 2 ? "s" : "") + " so)"
                                                      : ""));
        return std::move(log);
    };
    for (const Line& line : split_lines(text)) {
        std::string_view l = line.text;
        while (!l.empty() && blank(l.back())) l.remove_suffix(1);
        if (l.empty() || l.front() == '#') continue;
        auto fail = [&](const std::string& why) -> Result<CanLog> {
            if (line.unterminated) {
                log.warnings.push_back(where(origin, line.number) + why + std::string(kCutShort));
                return finish();
            }
            return Error{where(origin, line.number) + why};
        };
        const auto cut = unterminated_last_line(line, origin, recorded, "its frame");
        if (cut && cut->dropped) {
            log.warnings.push_back(cut->warning);
            return finish();
        }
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
            ok = e1 == std::errc() && p1 == ts.data() + dot && e2 == std::errc() && p2 == ts.data() + ts.size() &&
                 frac >= 0;
        }
        if (!ok) return fail("the timestamp '" + std::string(ts) + "' is not <seconds>.<6 or 9 digits>");
        // Nanoseconds in 64 bits reach the year 2262; beyond is not a time (found by fuzzing).
        if (sec < 0 || sec > 9'000'000'000) return fail("the timestamp '" + std::string(ts) + "' is out of range");
        CanLogEntry e;
        e.t = sec * kNanosPerSecond + (digits == 6 ? frac * 1000 : frac);
        std::string_view rest = skip_blanks(l.substr(close + 1));
        const std::size_t sp = field_length(rest);
        if (sp == rest.size()) return fail("expected an interface name and a frame after the timestamp");
        e.interface = std::string(rest.substr(0, sp));
        std::string_view frame = skip_blanks(rest.substr(sp));
        // candump -l may add a direction flag after the frame (" R" / " T"): ignore it.
        frame = frame.substr(0, field_length(frame));
        std::string ignored;
        auto f = parse_can_frame(frame, &ignored);
        if (!f) return fail(f.error().message);
        if (!log.entries.empty() && e.t < log.entries.back().t) return fail("time goes backwards");
        if (!ignored.empty() && ignored_lines++ == 0)
            first_ignored = where(origin, line.number) + std::string(frame) + ": " + ignored;
        e.frame = *f;
        log.entries.push_back(std::move(e));
        if (cut) log.warnings.push_back(cut->warning);
    }
    return finish();
}

Result<CanLog> read_candump(const std::string& path, bool recorded) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    return parse_candump(*text, path, recorded);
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
