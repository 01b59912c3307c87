// DBC files (Vector's CAN database format): which messages a bus carries and what their bits
// mean. The parser reads VERSION, NS_, BS_, BU_, BO_ with SG_ (Intel and Motorola byte order,
// signed and unsigned, multiplexing), VAL_, VAL_TABLE_, SIG_VALTYPE_, CM_, BA_DEF_,
// BA_DEF_DEF_ and BA_; other sections are skipped with a warning. A syntax error names the
// file, line and column; so does a definition that would hide another (two messages of one
// id, two signals of one name in a message that can appear together). Two messages of one
// name and different ids are kept with a warning, as cantools keeps them.
//
// Bit numbering as DBC writes it: bit b of the frame is bit b % 8 of byte b / 8. An Intel
// (@1, little-endian) signal's start bit is its least significant bit and it runs upward; a
// Motorola (@0, big-endian) signal's start bit is its most significant bit and it runs down
// in "sawtooth" order (bit 0 of one byte is followed by bit 7 of the next).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "base/result.h"

namespace vergence::devices::can {

enum class ByteOrder : std::uint8_t { intel, motorola };
enum class ValueType : std::uint8_t { integer, float32, float64 };  // SIG_VALTYPE_ 0, 1, 2

using AttributeValue = std::variant<double, std::string>;

// A whole number exactly: every raw value of a signal (-2^63 .. 2^64 - 1) and the VAL_ values
// beyond, as cantools keeps them in Python ints.
__extension__ typedef __int128 RawInt;
std::string to_string(RawInt v);

struct ValueLabel {
    RawInt value = 0;
    std::string label;
};

struct Signal {
    std::string name;
    std::uint32_t start_bit = 0;  // as the DBC writes it (see above)
    std::uint32_t length = 1;  // bits, 1..64
    ByteOrder order = ByteOrder::intel;
    bool is_signed = false;
    ValueType type = ValueType::integer;
    double factor = 1, offset = 0;  // physical = raw * factor + offset
    std::string factor_text = "1", offset_text = "0";  // as written: integers beyond 2^53 stay exact
    double min = 0, max = 0;  // physical range; [0|0] means none
    std::string unit;
    std::vector<std::string> receivers;
    bool multiplexor = false;  // M
    std::optional<std::uint64_t> multiplexed;  // m<k>: present only when the multiplexor is k
    std::vector<ValueLabel> labels;  // VAL_ (raw value -> label; a value given twice: the later)
    std::string comment;
    std::map<std::string, AttributeValue> attributes;
    int line = 0;  // where it was defined

    bool has_range() const { return min != 0 || max != 0; }
    // The label of a raw value, or nullptr.
    const std::string* label_of(RawInt raw) const;
};

struct Message {
    std::uint32_t id = 0;  // without the extended flag
    bool extended = false;  // 29-bit (the DBC id has bit 31 set)
    std::string name;
    std::uint32_t size = 0;  // bytes
    std::string sender;
    std::vector<Signal> signals;
    std::string comment;
    std::map<std::string, AttributeValue> attributes;
    std::optional<double> cycle_time_ms;  // GenMsgCycleTime (its own or the default), when > 0
    bool fd = false;  // CAN FD: longer than 8 bytes, or VFrameFormat says so
    int line = 0;

    // By name; a name given to signals of different multiplexer values (m1, m2) names the first.
    const Signal* signal(std::string_view name) const;
    const Signal* multiplexor() const;  // the M signal, or nullptr
};

struct AttributeDefinition {
    std::string name;
    std::string object;  // "", "BU_", "BO_", "SG_", "EV_"
    std::string type;  // INT, HEX, FLOAT, STRING, ENUM
    std::vector<std::string> enum_values;
    std::optional<AttributeValue> default_value;
};

struct Database {
    std::string version;
    std::vector<std::string> nodes;
    std::vector<Message> messages;
    std::map<std::string, std::vector<ValueLabel>> value_tables;
    std::vector<AttributeDefinition> attributes;
    std::vector<std::string> warnings;  // sections skipped, odd but accepted input

    const Message* message(std::uint32_t id, bool extended) const;
    const Message* message(std::string_view name) const;  // of two with the name, the later (cantools)
};

Result<Database> parse_dbc(std::string_view text, const std::string& origin);
Result<Database> read_dbc(const std::string& path);

}  // namespace vergence::devices::can
