#include "devices/record/usb_log.h"
#include "base/input_file.h"

#include <cstdio>

#include "devices/record/tum.h"

namespace vergence::devices::record {
namespace {

std::string hex16(std::uint16_t v) {
    char b[8];
    std::snprintf(b, sizeof b, "%04x", v);
    return b;
}

std::string hex8(std::uint8_t v) {
    std::string s;
    append_hex_byte(s, v);
    return s;
}

void append_bytes(std::string& out, const std::vector<std::uint8_t>& data) {
    out += std::to_string(data.size());
    for (std::uint8_t b : data) {
        out += ' ';
        append_hex_byte(out, b);
    }
}

// "len b0 b1 ..." from words[i]; for IN transfers only the length.
bool read_counted(const std::vector<std::string_view>& w, std::size_t i, bool with_bytes, std::uint16_t& len,
                  std::vector<std::uint8_t>& bytes) {
    if (i >= w.size() || !parse_whole(w[i], len)) return false;
    if (!with_bytes) return w.size() == i + 1;
    if (w.size() != i + 1 + len) return false;
    bytes.resize(len);
    for (std::size_t k = 0; k < len; ++k)
        if (!parse_hex_byte(w[i + 1 + k], bytes[k])) return false;
    return true;
}

// A "D:" line's words: vendor, product, class, subclass and protocol in hex, then the name
// (everything after the fifth word, `body` being the line after its tag).
Status device_line(const std::vector<std::string_view>& w, std::string_view body, UsbDeviceInfo& info) {
    std::uint32_t v = 0, p = 0, c = 0, sc = 0, pr = 0;
    if (w.size() < 5 || !parse_hex(w[0], v) || !parse_hex(w[1], p) || !parse_hex(w[2], c) || !parse_hex(w[3], sc) ||
        !parse_hex(w[4], pr))
        return Error{"expected 'D: <vendor> <product> <class> <subclass> <protocol> <name>'"};
    // USB descriptors' idVendor and idProduct are 16 bits, the interface's class, subclass and
    // protocol 8 (USB 2.0, 9.6.1 and 9.6.5).
    if (v > 0xFFFF || p > 0xFFFF || c > 0xFF || sc > 0xFF || pr > 0xFF)
        return Error{"'D: " + std::string(w[0]) + " " + std::string(w[1]) + " " + std::string(w[2]) + " " +
                     std::string(w[3]) + " " + std::string(w[4]) +
                     "': the vendor and product are 0..ffff, the class, subclass and protocol 0..ff (hex)"};
    info.vendor = static_cast<std::uint16_t>(v);
    info.product = static_cast<std::uint16_t>(p);
    info.interface_class = static_cast<std::uint8_t>(c);
    info.interface_subclass = static_cast<std::uint8_t>(sc);
    info.interface_protocol = static_cast<std::uint8_t>(pr);
    const std::size_t name_at = static_cast<std::size_t>(w[4].data() + w[4].size() - body.data());
    std::string_view name = body.substr(name_at);
    while (!name.empty() && name.front() == ' ') name.remove_prefix(1);
    info.name = std::string(name);
    return {};
}

// An "S:" line's words from the third (the time and the transfer id come first): the type,
// the endpoint, a control transfer's setup, then the length and an OUT transfer's bytes.
Status submitted_transfer(const std::vector<std::string_view>& w, UsbTransfer& t) {
    const std::string_view type = w[2];
    std::uint32_t ep = 0;
    if (w.size() < 4 || !parse_hex(w[3], ep) || ep > 0xFF) return Error{"expected a transfer type and endpoint"};
    t.endpoint = static_cast<std::uint8_t>(ep);
    std::size_t next = 4;
    bool in = t.in();
    if (type == "control") {
        t.type = UsbTransferType::control;
        std::uint32_t rt = 0, rq = 0, val = 0, idx = 0;
        if (w.size() < 9 || !parse_hex(w[4], rt) || !parse_hex(w[5], rq) || !parse_hex(w[6], val) ||
            !parse_hex(w[7], idx) || rt > 0xFF || rq > 0xFF || val > 0xFFFF || idx > 0xFFFF)
            return Error{"a control transfer needs bmRequestType bRequest wValue wIndex"};
        t.setup = {static_cast<std::uint8_t>(rt), static_cast<std::uint8_t>(rq), static_cast<std::uint16_t>(val),
                   static_cast<std::uint16_t>(idx), 0};
        in = rt & 0x80;
        next = 8;
    } else if (type == "interrupt") {
        t.type = UsbTransferType::interrupt;
    } else if (type == "bulk") {
        t.type = UsbTransferType::bulk;
    } else {
        return Error{"unknown transfer type '" + std::string(type) + "'"};
    }
    std::uint16_t len = 0;
    if (!read_counted(w, next, !in, len, t.data)) return Error{"the length and bytes do not agree"};
    t.length = len;
    if (t.type == UsbTransferType::control) t.setup.length = len;
    return {};
}

// A "C:" line's words from the third: the status, then the length and the bytes.
Status completion(const std::vector<std::string_view>& w, UsbStatus& status, std::vector<std::uint8_t>& data) {
    bool known = false;
    for (UsbStatus s : {UsbStatus::completed, UsbStatus::timed_out, UsbStatus::stalled, UsbStatus::no_device,
                        UsbStatus::overflow, UsbStatus::error, UsbStatus::cancelled})
        if (w[2] == usb_status_name(s)) {
            status = s;
            known = true;
        }
    if (!known) return Error{"unknown status '" + std::string(w[2]) + "'"};
    std::uint16_t len = 0;
    if (!read_counted(w, 3, true, len, data)) return Error{"the length and bytes do not agree"};
    return {};
}

}  // namespace

std::string format_usb_transfer(const UsbTransfer& t) {
    std::string out = std::string(usb_transfer_type_name(t.type)) + " " + hex8(t.endpoint);
    if (t.type == UsbTransferType::control) {
        out += " " + hex8(t.setup.request_type) + " " + hex8(t.setup.request) + " " + hex16(t.setup.value) + " " +
               hex16(t.setup.index);
        if (t.setup.request_type & 0x80) out += " " + std::to_string(t.setup.length);
        else {
            out += ' ';
            append_bytes(out, t.data);
        }
        return out;
    }
    if (t.in()) out += " " + std::to_string(t.length);
    else {
        out += ' ';
        append_bytes(out, t.data);
    }
    return out;
}

Result<UsbLog> parse_usb_log(std::string_view text, const std::string& origin, bool recorded) {
    UsbLog log;
    Duration last = 0;
    for (const Line& line : split_lines(text)) {
        if (line.text.empty() || line.text.front() == '#') continue;
        const std::string at = where(origin, line.number);
        auto fail = [&](const std::string& why) -> Result<UsbLog> {
            if (line.unterminated) {
                log.warnings.push_back(at + why + std::string(kCutShort));
                return std::move(log);
            }
            return Error{at + why};
        };
        const auto cut = unterminated_last_line(line, origin, recorded, "its last field");
        if (cut && cut->dropped) {
            log.warnings.push_back(cut->warning);
            return log;
        }
        if (line.text.size() < 3 || line.text[1] != ':') return fail("expected a line starting 'D:', 'S:' or 'C:'");
        const auto w = split_words(line.text.substr(2), " ");  // spaces only: a tab is part of a word
        const char tag = line.text[0];
        if (tag == 'D') {
            if (Status d = device_line(w, line.text.substr(2), log.info); !d) return fail(d.error().message);
            if (cut) log.warnings.push_back(cut->warning);
            continue;
        }
        if (w.size() < 3) return fail("too few fields");
        Duration t = 0;
        std::uint64_t id = 0;
        if (!parse_seconds(w[0], t) || !parse_whole(w[1], id))
            return fail("expected '<seconds> <transfer id>' after the tag");
        if (t < last) return fail("time goes backwards");
        if (tag == 'S') {
            UsbSubmitEntry e{t, id, {}, line.number};
            if (Status sub = submitted_transfer(w, e.transfer); !sub) return fail(sub.error().message);
            log.entries.emplace_back(std::move(e));
        } else if (tag == 'C') {
            UsbCompleteEntry e{t, id, UsbStatus::completed, {}, line.number};
            if (Status c = completion(w, e.status, e.data); !c) return fail(c.error().message);
            log.entries.emplace_back(std::move(e));
        } else {
            return fail("unknown line type '" + std::string(1, tag) + ":'");
        }
        last = t;
        if (cut) log.warnings.push_back(cut->warning);
    }
    return log;
}

Result<UsbLog> read_usb_log(const std::string& path, bool recorded) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    return parse_usb_log(*text, path, recorded);
}

Result<UsbLogWriter> UsbLogWriter::create(const std::string& path, const UsbDeviceInfo& info) {
    auto w = LineWriter::create(path);
    if (!w) return w.error();
    UsbLogWriter out(std::move(*w));
    char d[96];
    std::snprintf(d, sizeof d, "D: %04x %04x %02x %02x %02x ", info.vendor, info.product, info.interface_class,
                  info.interface_subclass, info.interface_protocol);
    if (auto s = out.out_.write("# vergence usb log: times in seconds since the start"); !s) return s.error();
    if (auto s = out.out_.write(d + info.name); !s) return s.error();
    return out;
}

Status UsbLogWriter::submitted(Duration t, std::uint64_t id, const UsbTransfer& transfer) {
    return out_.write("S: " + format_seconds(t) + " " + std::to_string(id) + " " + format_usb_transfer(transfer));
}

Status UsbLogWriter::completed(Duration t, const UsbCompletion& c) {
    std::string line =
        "C: " + format_seconds(t) + " " + std::to_string(c.id) + " " + std::string(usb_status_name(c.status)) + " ";
    append_bytes(line, c.data);
    return out_.write(line);
}

}  // namespace vergence::devices::record
