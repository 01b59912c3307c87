#include "devices/can/dbc_codec.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstring>
#include <optional>
#include <string_view>
#include <vector>

namespace vergence::devices::can {
namespace {
// 72 bits hold any signal (64 bits not aligned to a byte span 9 bytes).
__extension__ typedef unsigned __int128 Wide;

// Whole numbers of any size, for cantools' exact integer scaling (Python ints): raw * factor
// + offset where factor and offset may be any whole double (1e300 is a 997-bit integer).
// Sign and magnitude, 32-bit limbs from the least significant.
class BigInt {
public:
    BigInt() = default;
    explicit BigInt(RawInt v) : negative_(v < 0) {
        Wide u = v < 0 ? Wide(0) - static_cast<Wide>(v) : static_cast<Wide>(v);
        for (; u; u >>= 32) limbs_.push_back(static_cast<std::uint32_t>(u));
    }
    // "[+|-]digits", as Python's int() reads a DBC number written as an integer.
    static std::optional<BigInt> parse(std::string_view s) {
        BigInt v;
        if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
            v.negative_ = s[0] == '-';
            s.remove_prefix(1);
        }
        if (s.empty()) return std::nullopt;
        for (char c : s) {
            if (c < '0' || c > '9') return std::nullopt;
            v.multiply_add(10, static_cast<std::uint32_t>(c - '0'));
        }
        v.trim();
        return v;
    }
    // A finite whole double exactly (Python's int(float)).
    static BigInt from_whole(double d) {
        int e = 0;
        const double m = std::frexp(std::abs(d), &e);  // |d| = m * 2^e, 0.5 <= m < 1
        if (e <= 64) return BigInt(static_cast<RawInt>(d));
        BigInt v(static_cast<RawInt>(std::ldexp(m, 53)));  // the 53-bit significand
        v.shift_left(static_cast<unsigned>(e - 53));
        v.negative_ = d < 0;
        return v;
    }
    friend BigInt operator*(const BigInt& a, const BigInt& b) {
        BigInt r;
        r.limbs_.assign(a.limbs_.size() + b.limbs_.size(), 0);
        for (std::size_t i = 0; i < a.limbs_.size(); ++i) {
            std::uint64_t carry = 0;
            for (std::size_t j = 0; j < b.limbs_.size(); ++j) {
                const std::uint64_t t = std::uint64_t{a.limbs_[i]} * b.limbs_[j] + r.limbs_[i + j] + carry;
                r.limbs_[i + j] = static_cast<std::uint32_t>(t);
                carry = t >> 32;
            }
            r.limbs_[i + b.limbs_.size()] = static_cast<std::uint32_t>(carry);
        }
        r.negative_ = a.negative_ != b.negative_;
        r.trim();
        return r;
    }
    friend BigInt operator+(const BigInt& a, const BigInt& b) {
        if (a.negative_ == b.negative_) {
            BigInt r = add_magnitudes(a, b);
            r.negative_ = a.negative_;
            r.trim();
            return r;
        }
        const bool a_bigger = compare_magnitudes(a, b) >= 0;
        BigInt r = a_bigger ? subtract_magnitudes(a, b) : subtract_magnitudes(b, a);
        r.negative_ = a_bigger ? a.negative_ : b.negative_;
        r.trim();
        return r;
    }
    std::string decimal() const {
        if (limbs_.empty()) return "0";
        std::vector<std::uint32_t> q = limbs_;
        std::string digits;  // from the least significant
        while (!q.empty()) {
            std::uint64_t rem = 0;
            for (std::size_t i = q.size(); i-- > 0;) {
                const std::uint64_t cur = rem << 32 | q[i];
                q[i] = static_cast<std::uint32_t>(cur / 1'000'000'000u);
                rem = cur % 1'000'000'000u;
            }
            while (!q.empty() && q.back() == 0) q.pop_back();
            for (int k = 0; k < 9 && (!q.empty() || rem); ++k, rem /= 10) digits += static_cast<char>('0' + rem % 10);
        }
        if (negative_) digits += '-';
        return {digits.rbegin(), digits.rend()};
    }
    // Correctly rounded (to nearest, ties to even), as Python's float(int); infinite when
    // beyond a double (where Python raises OverflowError).
    double to_double() const {
        if (limbs_.empty()) return 0;
        const std::size_t bits = 32 * limbs_.size() - static_cast<std::size_t>(std::countl_zero(limbs_.back()));
        std::uint64_t top = 0;  // the 64 most significant bits, the rest folded into a sticky bit
        bool sticky = false;
        for (std::size_t b = bits; b-- > 0;) {
            const bool bit = limbs_[b / 32] >> (b % 32) & 1;
            if (bits - b <= 64) top = top << 1 | bit;
            else sticky = sticky || bit;
        }
        if (sticky) top |= 1;  // below the 53 kept bits and the rounding bit: breaks ties only
        const double v = std::ldexp(static_cast<double>(top), static_cast<int>(bits > 64 ? bits - 64 : 0));
        return negative_ ? -v : v;
    }

private:
    void multiply_add(std::uint32_t mul, std::uint32_t add) {
        std::uint64_t carry = add;
        for (std::uint32_t& l : limbs_) {
            const std::uint64_t t = std::uint64_t{l} * mul + carry;
            l = static_cast<std::uint32_t>(t);
            carry = t >> 32;
        }
        if (carry) limbs_.push_back(static_cast<std::uint32_t>(carry));
    }
    void shift_left(unsigned n) {
        limbs_.insert(limbs_.begin(), n / 32, 0);
        if (n % 32) {
            std::uint32_t carry = 0;
            for (std::uint32_t& l : limbs_) {
                const std::uint32_t next = l >> (32 - n % 32);
                l = l << (n % 32) | carry;
                carry = next;
            }
            if (carry) limbs_.push_back(carry);
        }
        trim();
    }
    void trim() {
        while (!limbs_.empty() && limbs_.back() == 0) limbs_.pop_back();
        if (limbs_.empty()) negative_ = false;
    }
    static int compare_magnitudes(const BigInt& a, const BigInt& b) {
        if (a.limbs_.size() != b.limbs_.size()) return a.limbs_.size() < b.limbs_.size() ? -1 : 1;
        for (std::size_t i = a.limbs_.size(); i-- > 0;)
            if (a.limbs_[i] != b.limbs_[i]) return a.limbs_[i] < b.limbs_[i] ? -1 : 1;
        return 0;
    }
    static BigInt add_magnitudes(const BigInt& a, const BigInt& b) {
        BigInt r;
        std::uint64_t carry = 0;
        for (std::size_t i = 0; i < std::max(a.limbs_.size(), b.limbs_.size()); ++i) {
            const std::uint64_t t =
                carry + (i < a.limbs_.size() ? a.limbs_[i] : 0u) + (i < b.limbs_.size() ? b.limbs_[i] : 0u);
            r.limbs_.push_back(static_cast<std::uint32_t>(t));
            carry = t >> 32;
        }
        if (carry) r.limbs_.push_back(static_cast<std::uint32_t>(carry));
        return r;
    }
    static BigInt subtract_magnitudes(const BigInt& a, const BigInt& b) {  // |a| >= |b|
        BigInt r;
        std::int64_t borrow = 0;
        for (std::size_t i = 0; i < a.limbs_.size(); ++i) {
            std::int64_t t = std::int64_t{a.limbs_[i]} - (i < b.limbs_.size() ? b.limbs_[i] : 0u) - borrow;
            borrow = t < 0;
            if (t < 0) t += std::int64_t{1} << 32;
            r.limbs_.push_back(static_cast<std::uint32_t>(t));
        }
        return r;
    }

    bool negative_ = false;
    std::vector<std::uint32_t> limbs_;
};

bool whole(double v) { return std::isfinite(v) && v == std::floor(v); }

// A factor or offset as cantools holds it: a Python int when the DBC wrote an integer, the
// double's exact value when it wrote a whole number otherwise ("2.0", "1e20").
BigInt exact(const std::string& text, double value) {
    if (auto v = BigInt::parse(text)) return *v;
    return BigInt::from_whole(value);
}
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

RawInt raw_integer(const Signal& s, std::uint64_t bits) {
    if (!s.is_signed || s.type != ValueType::integer) return static_cast<RawInt>(bits);
    if (s.length < 64 && (bits >> (s.length - 1) & 1)) bits |= ~0ull << s.length;
    return static_cast<RawInt>(static_cast<std::int64_t>(bits));
}

RawRange raw_range(const Signal& s) {
    const int n = static_cast<int>(s.length);
    if (s.is_signed && s.type == ValueType::integer) return {-(RawInt(1) << (n - 1)), (RawInt(1) << (n - 1)) - 1};
    return {0, (RawInt(1) << n) - 1};
}

std::string RawRange::text() const { return to_string(lo) + " to " + to_string(hi); }

bool integer_scaling(const Signal& s) { return s.type == ValueType::integer && whole(s.factor) && whole(s.offset); }

double physical_value(const Signal& s, std::uint64_t bits) {
    double raw = 0;
    switch (s.type) {
        case ValueType::float32:
            raw = static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
            break;
        case ValueType::float64: raw = std::bit_cast<double>(bits); break;
        case ValueType::integer: {
            const RawInt r = raw_integer(s, bits);
            raw = static_cast<double>(r);
            if (std::abs(raw * s.factor) < 0x1p53) break;  // doubles are exact where cantools' ints are
            // Past 2^53 cantools' Python ints keep what doubles round: the whole result for
            // integer scaling, raw * factor where the DBC writes the factor as an integer.
            if (integer_scaling(s))
                return (BigInt(r) * exact(s.factor_text, s.factor) + exact(s.offset_text, s.offset)).to_double();
            if (auto f = BigInt::parse(s.factor_text)) return (BigInt(r) * *f).to_double() + s.offset;
            break;
        }
    }
    if (s.type != ValueType::integer && s.factor == 1 && s.offset == 0) return raw;  // cantools' IdentityConversion
    return raw * s.factor + s.offset;
}

std::string physical_text(const Signal& s, std::uint64_t bits) {
    if (!integer_scaling(s)) return python_float_text(physical_value(s, bits));
    const RawInt raw = raw_integer(s, bits);
    // In 128 bits while factor and offset are below 2^53 (where the doubles are the integers
    // the DBC wrote) and the result fits; beyond, in BigInt.
    RawInt product = 0, sum = 0;
    if (std::abs(s.factor) < 0x1p53 && std::abs(s.offset) < 0x1p53 &&
        !__builtin_mul_overflow(raw, static_cast<RawInt>(s.factor), &product) &&
        !__builtin_add_overflow(product, static_cast<RawInt>(s.offset), &sum))
        return to_string(sum);
    return (BigInt(raw) * exact(s.factor_text, s.factor) + exact(s.offset_text, s.offset)).decimal();
}

std::string python_float_text(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v < 0 ? "-inf" : "inf";
    // The shortest round-trip digits and their exponent, then Python's float_repr_style
    // 'short' layout (Python/pystrtod.c, mode 'r'): fixed for -4 <= e < 16, else d.ddde+XX.
    char buf[40];
    const auto r = std::to_chars(buf, buf + sizeof buf, std::abs(v), std::chars_format::scientific);
    const std::string_view sci(buf, static_cast<std::size_t>(r.ptr - buf));
    const std::size_t e_at = sci.find('e');
    std::string digits;
    for (char c : sci.substr(0, e_at))
        if (c != '.') digits += c;
    int exp10 = 0;
    std::from_chars(sci.data() + e_at + 1 + (sci[e_at + 1] == '+'), sci.data() + sci.size(), exp10);
    std::string out = std::signbit(v) ? "-" : "";
    const int point = exp10 + 1;  // digits before the decimal point
    if (exp10 < -4 || exp10 >= 16) {
        out += digits.substr(0, 1);
        if (digits.size() > 1) out += "." + digits.substr(1);
        char e[16];
        std::snprintf(e, sizeof e, "e%c%02d", exp10 < 0 ? '-' : '+', std::abs(exp10));
        return out + e;
    }
    if (point <= 0) return out + "0." + std::string(static_cast<std::size_t>(-point), '0') + digits;
    if (static_cast<std::size_t>(point) >= digits.size())
        return out + digits + std::string(static_cast<std::size_t>(point) - digits.size(), '0') + ".0";
    return out + digits.substr(0, static_cast<std::size_t>(point)) + "." +
           digits.substr(static_cast<std::size_t>(point));
}

namespace {
std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

// The bits of a raw value (physical before factor and offset). `physical` is the value asked
// for, as errors name it ("" when the raw value itself was given).
Result<std::uint64_t> raw_bits(const Signal& s, double raw, const std::string& physical) {
    auto needs = [&](const std::string& value) {
        return "signal " + s.name + ": " + (physical.empty() ? "raw value " : physical + " needs raw value ") + value;
    };
    if (s.type == ValueType::float32) {
        // As Python's struct.pack('f'): rounded to the nearest float, an error when a finite
        // value rounds past the largest (half an ulp above FLT_MAX, 2^103).
        if (std::isfinite(raw) && std::abs(raw) > FLT_MAX) {
            if (std::abs(raw) >= static_cast<double>(FLT_MAX) + 0x1p103)
                return Error{needs(number(raw)) + ", beyond a 32-bit float (at most 3.402823466e+38)"};
            return std::uint64_t{std::bit_cast<std::uint32_t>(raw > 0 ? FLT_MAX : -FLT_MAX)};
        }
        return std::uint64_t{std::bit_cast<std::uint32_t>(static_cast<float>(raw))};
    }
    if (s.type == ValueType::float64) return std::bit_cast<std::uint64_t>(raw);
    if (!std::isfinite(raw)) return Error{needs(number(raw)) + ", not a number"};
    // Python's round(), which cantools encodes with: halves to even (the default rounding mode).
    const double r = std::nearbyint(raw);
    // Compared with the range's ends as doubles: lo and hi + 1 are powers of two, which
    // doubles hold exactly (hi itself, 2^64 - 1, would round to 2^64).
    const RawRange range = raw_range(s);
    if (r < static_cast<double>(range.lo) || r >= static_cast<double>(range.hi) + 1.0)
        return Error{needs(python_float_text(r)) + ", beyond its " + std::to_string(s.length) +
                     (s.is_signed ? " signed" : " unsigned") + " bits (" + range.text() + ")"};
    const std::uint64_t mask = s.length >= 64 ? ~0ull : (1ull << s.length) - 1;
    // Doubles at or above 2^63 do not convert to int64: go through uint64 for those.
    const std::uint64_t bits =
        r < 0 ? static_cast<std::uint64_t>(static_cast<std::int64_t>(r)) : static_cast<std::uint64_t>(r);
    return bits & mask;
}
}  // namespace

Result<std::uint64_t> encode_value(const Signal& s, double physical) {
    if (!std::isfinite(physical) && s.type == ValueType::integer)
        return Error{"signal " + s.name + ": " + number(physical) +
                     " is not a finite number, and its raw value is an integer"};
    // The DBC range with a little slack for decimal factors (0.1 is not exact in binary).
    const double slack = std::abs(s.factor) * 1e-6;
    if (s.has_range() && (physical < s.min - slack || physical > s.max + slack))
        return Error{"signal " + s.name + ": " + number(physical) + " is outside its range [" + number(s.min) + ", " +
                     number(s.max) + "]" + (s.unit.empty() ? "" : " " + s.unit)};
    const double scaled = s.factor == 1 && s.offset == 0 ? physical : (physical - s.offset) / s.factor;
    return raw_bits(s, scaled, number(physical));
}

Result<std::uint64_t> encode_raw(const Signal& s, double raw) { return raw_bits(s, raw, ""); }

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
        // cantools looks the raw value up in its choices: a float's raw value finds the label
        // of the integer it equals (1.0 finds 1).
        if (s.type == ValueType::integer) {
            d.label = s.label_of(d.raw);
        } else {
            const double r = s.type == ValueType::float32
                                 ? static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(d.bits)))
                                 : std::bit_cast<double>(d.bits);
            if (whole(r) && std::abs(r) < 0x1p126) d.label = s.label_of(static_cast<RawInt>(r));
        }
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
    if (!f.fd && f.len > 8)
        return Error{"message " + m.name + ": " + std::to_string(m.size) + " bytes in a classic frame"};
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
        // A name under several multiplexer values: the signal of the value being sent.
        for (const Signal& o : m.signals)
            if (s->multiplexed && mux && o.name == name && o.multiplexed == mux) s = &o;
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
        if (s.is_signed && s.type == ValueType::integer) f.sign_bit = 1ull << (s.length - 1);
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
