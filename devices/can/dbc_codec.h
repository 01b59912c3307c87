// Decoding and encoding CAN frames through a DBC: raw bits at a signal's place in either byte
// order, sign extension, IEEE floats, physical = raw * factor + offset, value labels and
// multiplexing. A CompiledMessage turns a message's signals into flat bit spans once, so
// decoding a frame is a loop of a few byte loads and shifts per signal.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/result.h"
#include "devices/can/dbc.h"
#include "devices/can_transport.h"

namespace vergence::devices::can {

// Where a signal's bits are: the bytes it touches and how to shift them into place.
struct BitSpan {
    std::uint16_t first_byte = 0, last_byte = 0;  // inclusive
    std::uint8_t shift = 0;  // right shift of the assembled bytes
    std::uint8_t length = 1;
    bool motorola = false;
    std::uint64_t mask = 1;
};
BitSpan bit_span(const Signal& s);

std::uint64_t extract_bits(const BitSpan& b, std::span<const std::uint8_t> data);  // data holds the span
void insert_bits(const BitSpan& b, std::span<std::uint8_t> data, std::uint64_t bits);

// The raw value exactly: sign-extended for signed signals, unsigned up to 2^64 - 1 otherwise.
RawInt raw_integer(const Signal& s, std::uint64_t bits);
// The raw values a signal's bits hold: 0 .. 2^n - 1, or -2^(n-1) .. 2^(n-1) - 1 for a signed
// integer signal (a float signal's raw value is its bits, unsigned).
struct RawRange {
    RawInt lo = 0, hi = 0;
    bool contains(RawInt v) const { return v >= lo && v <= hi; }
    std::string text() const;  // "0 to 255"
};
RawRange raw_range(const Signal& s);
// The physical value of raw bits as a double: floats reinterpreted, integers scaled.
double physical_value(const Signal& s, std::uint64_t bits);
// cantools' rule (database/conversion.py): an integer signal whose factor and offset are
// whole numbers has whole physical values, exact at any size (Python ints); any other
// signal's are floats (raw * factor + offset in doubles; a float signal of factor 1 and
// offset 0 its raw value as is).
bool integer_scaling(const Signal& s);
// The physical value as `cantools decode` prints it: the exact integer for integer scaling
// ("16045690984833335023", "-36893488147419103230"), otherwise the double as Python's repr.
std::string physical_text(const Signal& s, std::uint64_t bits);
// Python's repr() of a float: the shortest digits that read back, fixed notation with ".0"
// for exponents -5 < e < 16, else "1e+16", "1.5e-07"; "nan", "inf", "-inf".
std::string python_float_text(double v);
// The raw bits for a physical value: checked against the signal's [min|max] (when it has
// one) and against what its bits can hold; rounded to the nearest raw step, halves to even
// (Python's round(), as cantools encodes); a float signal's value must fit its float (or be
// an infinity or NaN).
Result<std::uint64_t> encode_value(const Signal& s, double physical);
// The bits of a raw value, before factor and offset (a GenSigStartValue, a button's value):
// as encode_value after its scaling, without the [min|max] check. A float signal's raw value
// is its float (cantools' raw values of SIG_VALTYPE_ signals), so 1.0 is 0x3F800000.
Result<std::uint64_t> encode_raw(const Signal& s, double raw);

struct DecodedSignal {
    const Signal* signal = nullptr;
    std::uint64_t bits = 0;
    RawInt raw = 0;  // raw_integer (for floats, the bits as an unsigned integer)
    double value = 0;  // physical, as a double (physical_text has it exactly)
    const std::string* label = nullptr;  // VAL_ of the raw value, or nullptr
};

struct DecodedMessage {
    const Message* message = nullptr;
    std::vector<DecodedSignal> signals;  // in the DBC's order; multiplexed ones only when selected
};

// The message a frame carries (by id and id width) and its signals that lie within the
// frame's data; nullopt for frames the DBC does not describe, remote and error frames.
std::optional<DecodedMessage> decode_frame(const Database& db, const CanFrame& f);
DecodedMessage decode_message(const Message& m, const CanFrame& f);

// A frame of message `m` with the given physical values (signals not named are raw 0; a
// multiplexed message needs its multiplexor's value, and only the signals it selects may be
// named). Errors name the signal and the limit.
Result<CanFrame> encode_message(const Message& m, const std::map<std::string, double>& values);

// A message's signals as bit spans, for decoding many frames of one message fast.
class CompiledMessage {
public:
    explicit CompiledMessage(const Message& m);
    const Message& message() const { return *message_; }
    // Physical values of every non-multiplexed signal, in the DBC's order, into `out` (one
    // per signal). The frame must hold the message's bytes; false when it is shorter.
    bool decode(std::span<const std::uint8_t> data, std::span<double> out) const;
    std::size_t size() const { return fields_.size(); }

private:
    struct Field {
        BitSpan span;
        double factor, offset;
        std::uint64_t sign_bit;  // 0 for unsigned
        ValueType type;
    };
    const Message* message_;
    std::vector<Field> fields_;
    std::size_t min_bytes_ = 0;
};

}  // namespace vergence::devices::can
