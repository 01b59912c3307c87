#include "devices/can/dbc_codec.h"

#include <bit>
#include <cmath>
#include <cstring>

namespace vergence::devices::can {
namespace {
// 72 bits hold any signal (64 bits not aligned to a byte span 9 bytes).
__extension__ typedef unsigned __int128 Wide;
}  // namespace

BitSpan bit_span(const Signal& s) {
    BitSpan b;
    b.length = static_cast<std::uint8_t>(s.length);
    b.mask = s.length >= 64 ? ~0ull : (1ull << s.length) - 1;
    if (s.order == ByteOrder::intel) {
        const std::uint32_t last = s.start_bit + s.length - 1;
        b.first_byte = static_cast<std::uint16_t>(s.start_bit / 8);
        b.last_byte = static_cast<std::uint16_t>(last / 8);
        b.shift = static_cast<std::uint8_t>(s.start_bit % 8);
    } else {
        // In big-endian numbering (bit 7 of byte 0 is 0) a Motorola signal is a contiguous run
        // from its msb: the DBC start bit (byte, bit) is index byte * 8 + (7 - bit).
        b.motorola = true;
        const std::uint32_t msb = (s.start_bit / 8) * 8 + (7 - s.start_bit % 8), lsb = msb + s.length - 1;
        b.first_byte = static_cast<std::uint16_t>(msb / 8);
        b.last_byte = static_cast<std::uint16_t>(lsb / 8);
        b.shift = static_cast<std::uint8_t>(7 - lsb % 8);
    }
    return b;
}

std::uint64_t extract_bits(const BitSpan& b, std::span<const std::uint8_t> data) {
    // At most 9 bytes (a 64-bit signal not aligned to a byte): 72 bits in a 128-bit word.
    Wide acc = 0;
    if (b.motorola) {
        for (std::size_t i = b.first_byte; i <= b.last_byte; ++i) acc = acc << 8 | data[i];
    } else {
        for (std::size_t i = b.last_byte + 1; i-- > b.first_byte;) acc = acc << 8 | data[i];
    }
    return static_cast<std::uint64_t>(acc >> b.shift) & b.mask;
}

void insert_bits(const BitSpan& b, std::span<std::uint8_t> data, std::uint64_t bits) {
    const Wide field = static_cast<Wide>(bits & b.mask) << b.shift;
    const Wide keep = ~(static_cast<Wide>(b.mask) << b.shift);
    const std::size_t n = b.last_byte - b.first_byte + 1u;
    for (std::size_t k = 0; k < n; ++k) {
        // Byte k of the run, counted from the least significant end of the assembled word.
        const std::size_t i = b.motorola ? b.last_byte - k : b.first_byte + k;
        const auto f = static_cast<std::uint8_t>(field >> (8 * k));
        const auto m = static_cast<std::uint8_t>(keep >> (8 * k));
        data[i] = static_cast<std::uint8_t>((data[i] & m) | f);
    }
}

std::int64_t raw_integer(const Signal& s, std::uint64_t bits) {
    if (s.is_signed && s.length < 64 && (bits >> (s.length - 1) & 1)) bits |= ~0ull << s.length;
    return static_cast<std::int64_t>(bits);
}

double physical_value(const Signal& s, std::uint64_t bits) {
    switch (s.type) {
        case ValueType::float32: return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits))) * s.factor + s.offset;
        case ValueType::float64: return std::bit_cast<double>(bits) * s.factor + s.offset;
        case ValueType::integer: break;
    }
    const double raw = s.is_signed ? static_cast<double>(raw_integer(s, bits)) : static_cast<double>(bits);
    return raw * s.factor + s.offset;
}

namespace {
std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}
}  // namespace

Result<std::uint64_t> encode_value(const Signal& s, double physical) {
    if (!std::isfinite(physical) && s.type == ValueType::integer)
        return Error{"signal " + s.name + ": " + number(physical) + " is not a number"};
    // The DBC range with a little slack for decimal factors (0.1 is not exact in binary).
    const double slack = std::abs(s.factor) * 1e-6;
    if (s.has_range() && (physical < s.min - slack || physical > s.max + slack))
        return Error{"signal " + s.name + ": " + number(physical) + " is outside its range [" + number(s.min) + ", " +
                     number(s.max) + "]" + (s.unit.empty() ? "" : " " + s.unit)};
    const double scaled = (physical - s.offset) / s.factor;
    if (s.type == ValueType::float32) return std::uint64_t{std::bit_cast<std::uint32_t>(static_cast<float>(scaled))};
    if (s.type == ValueType::float64) return std::bit_cast<std::uint64_t>(scaled);
    const double raw = std::round(scaled);
    // What the bits hold: 0..2^n-1 unsigned, -2^(n-1)..2^(n-1)-1 signed.
    const double lo = s.is_signed ? -std::ldexp(1.0, static_cast<int>(s.length) - 1) : 0.0;
    const double hi = s.is_signed ? std::ldexp(1.0, static_cast<int>(s.length) - 1) - 1 : std::ldexp(1.0, static_cast<int>(s.length)) - 1;
    if (raw < lo || raw > hi)
        return Error{"signal " + s.name + ": " + number(physical) + " needs raw value " + number(raw) + ", beyond its " +
                     std::to_string(s.length) + (s.is_signed ? " signed" : " unsigned") + " bits"};
    const std::uint64_t mask = s.length >= 64 ? ~0ull : (1ull << s.length) - 1;
    // Doubles at or above 2^63 do not convert to int64: go through uint64 for those.
    const std::uint64_t bits = raw < 0 ? static_cast<std::uint64_t>(static_cast<std::int64_t>(raw))
                                       : (raw >= 9.2233720368547758e18 ? static_cast<std::uint64_t>(raw)
                                                                        : static_cast<std::uint64_t>(static_cast<std::int64_t>(raw)));
    return bits & mask;
}

DecodedMessage decode_message(const Message& m, const CanFrame& f) {
    DecodedMessage out;
    out.message = &m;
    const auto data = f.bytes();
    auto fits = [&](const BitSpan& b) { return b.last_byte < data.size(); };
    std::optional<std::uint64_t> mux;
    if (const Signal* ms = m.multiplexor()) {
        const BitSpan b = bit_span(*ms);
        if (fits(b)) mux = extract_bits(b, data);
    }
    for (const Signal& s : m.signals) {
        if (s.multiplexed && (!mux || *mux != *s.multiplexed)) continue;
        const BitSpan b = bit_span(s);
        if (!fits(b)) continue;
        DecodedSignal d;
        d.signal = &s;
        d.bits = extract_bits(b, data);
        d.raw = raw_integer(s, d.bits);
        d.value = physical_value(s, d.bits);
        d.label = s.type == ValueType::integer ? s.label_of(d.raw) : nullptr;
        out.signals.push_back(d);
    }
    return out;
}

std::optional<DecodedMessage> decode_frame(const Database& db, const CanFrame& f) {
    if (f.error || f.rtr) return std::nullopt;
    const Message* m = db.message(f.id, f.extended);
    if (!m) return std::nullopt;
    return decode_message(*m, f);
}

Result<CanFrame> encode_message(const Message& m, const std::map<std::string, double>& values) {
    CanFrame f;
    f.id = m.id;
    f.extended = m.extended;
    f.fd = m.fd;
    f.len = static_cast<std::uint8_t>(m.size);
    if (f.fd && !valid_fd_length(f.len))
        return Error{"message " + m.name + ": " + std::to_string(m.size) + " bytes is not a CAN FD length"};
    if (!f.fd && f.len > 8) return Error{"message " + m.name + ": " + std::to_string(m.size) + " bytes in a classic frame"};
    std::optional<std::uint64_t> mux;
    if (const Signal* ms = m.multiplexor()) {
        auto it = values.find(ms->name);
        if (it != values.end()) {
            auto bits = encode_value(*ms, it->second);
            if (!bits) return bits.error();
            mux = *bits;
        }
    }
    for (const auto& [name, v] : values) {
        const Signal* s = m.signal(name);
        if (!s) return Error{"message " + m.name + " has no signal " + name};
        if (s->multiplexed && (!mux || *mux != *s->multiplexed))
            return Error{"signal " + name + " of " + m.name + " is sent only when the multiplexor is " +
                         std::to_string(*s->multiplexed)};
        auto bits = encode_value(*s, v);
        if (!bits) return bits.error();
        insert_bits(bit_span(*s), {f.data.data(), f.len}, *bits);
    }
    return f;
}

CompiledMessage::CompiledMessage(const Message& m) : message_(&m) {
    for (const Signal& s : m.signals) {
        if (s.multiplexed) continue;
        Field f{bit_span(s), s.factor, s.offset, 0, s.type};
        if (s.is_signed && s.type == ValueType::integer && s.length < 64) f.sign_bit = 1ull << (s.length - 1);
        min_bytes_ = std::max<std::size_t>(min_bytes_, f.span.last_byte + 1u);
        fields_.push_back(f);
    }
}

bool CompiledMessage::decode(std::span<const std::uint8_t> data, std::span<double> out) const {
    if (data.size() < min_bytes_ || out.size() < fields_.size()) return false;
    for (std::size_t i = 0; i < fields_.size(); ++i) {
        const Field& f = fields_[i];
        const std::uint64_t bits = extract_bits(f.span, data);
        double raw;
        if (f.type == ValueType::integer) {
            // Sign extension by the xor-subtract trick: (x ^ s) - s for the sign bit s.
            raw = f.sign_bit ? static_cast<double>(static_cast<std::int64_t>((bits ^ f.sign_bit) - f.sign_bit))
                             : static_cast<double>(bits);
        } else if (f.type == ValueType::float32) {
            raw = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
        } else {
            raw = std::bit_cast<double>(bits);
        }
        out[i] = raw * f.factor + f.offset;
    }
    return true;
}

}  // namespace vergence::devices::can
