// The DBC parser and codec against the shared DBC examples and tests/data/can/hard_cases.dbc,
// whose expected values are worked out by hand in the file's comments.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "devices/can/dbc.h"
#include "devices/can/dbc_codec.h"
#include "tests/support/process.h"

using namespace vergence;
using namespace vergence::devices;
using namespace vergence::devices::can;

namespace {

Database load(const std::string& name) {
    auto db = read_dbc(test::source_dir() + "/tests/data/can/" + name);
    EXPECT_TRUE(db) << db.error().message;
    return db ? std::move(*db) : Database{};
}

CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> bytes, bool extended = false) {
    CanFrame f;
    f.id = id;
    f.extended = extended;
    f.len = static_cast<std::uint8_t>(bytes.size());
    f.fd = bytes.size() > 8;
    std::copy(bytes.begin(), bytes.end(), f.data.begin());
    return f;
}

double value(const DecodedMessage& m, const std::string& signal) {
    for (const auto& s : m.signals)
        if (s.signal->name == signal) return s.value;
    ADD_FAILURE() << "no signal " << signal;
    return NAN;
}

bool has(const DecodedMessage& m, const std::string& signal) {
    for (const auto& s : m.signals)
        if (s.signal->name == signal) return true;
    return false;
}

}  // namespace

TEST(Dbc, MotohawkExampleMessage) {
    const Database db = load("motohawk.dbc");
    EXPECT_EQ(db.version, "1.0");
    EXPECT_EQ(db.nodes, (std::vector<std::string>{"PCM1", "FOO"}));
    ASSERT_EQ(db.messages.size(), 1u);
    const Message& m = db.messages[0];
    EXPECT_EQ(m.id, 496u);
    EXPECT_EQ(m.name, "ExampleMessage");
    EXPECT_EQ(m.comment, "Example message used as template in MotoHawk models.");
    EXPECT_FALSE(m.cycle_time_ms);  // GenMsgCycleTime defaults to 0: none
    const Signal* t = m.signal("Temperature");
    ASSERT_TRUE(t);
    EXPECT_EQ(t->order, ByteOrder::motorola);
    EXPECT_TRUE(t->is_signed);
    EXPECT_EQ(t->receivers, (std::vector<std::string>{"PCM1", "FOO"}));
    EXPECT_EQ(t->unit, "degK");
    // The example: c0 06 e0 00 00 00 00 00 is Temperature 250.55, AverageRadius 3.2,
    // Enable 1 ("Enabled").
    const auto d = decode_frame(db, frame(496, {0xc0, 0x06, 0xe0, 0, 0, 0, 0, 0}));
    ASSERT_TRUE(d);
    EXPECT_NEAR(value(*d, "Temperature"), 250.55, 1e-9);
    EXPECT_NEAR(value(*d, "AverageRadius"), 3.2, 1e-12);
    EXPECT_EQ(value(*d, "Enable"), 1.0);
    for (const auto& s : d->signals)
        if (s.signal->name == "Enable") {
            ASSERT_TRUE(s.label);
            EXPECT_EQ(*s.label, "Enabled");
        }
}

TEST(Dbc, SocialledgeSignedEnumsAndMultiplexing) {
    const Database db = load("socialledge.dbc");
    EXPECT_EQ(db.nodes.size(), 5u);
    EXPECT_EQ(db.messages.size(), 5u);
    EXPECT_EQ(db.message("DRIVER_HEARTBEAT")->comment, "Sync message used to synchronize the controllers");
    EXPECT_EQ(db.message("DRIVER_HEARTBEAT")->cycle_time_ms, 1000.0);
    EXPECT_EQ(db.message("MOTOR_CMD")->cycle_time_ms, 100.0);
    // MOTOR_CMD 0x35: steer = low nibble 5, signed 4 bits, offset -5 -> 0; drive = 3.
    auto d = decode_frame(db, frame(101, {0x35}));
    ASSERT_TRUE(d);
    EXPECT_EQ(value(*d, "MOTOR_CMD_steer"), 0.0);
    EXPECT_EQ(value(*d, "MOTOR_CMD_drive"), 3.0);
    // 0x3A: steer nibble 0xA = -6 -> -11.
    d = decode_frame(db, frame(101, {0x3A}));
    EXPECT_EQ(value(*d, "MOTOR_CMD_steer"), -11.0);
    // SENSOR_SONARS, mux 0: err_count = 1 (bits 4..15), left = 0x064 = 100 -> 10.0.
    d = decode_frame(db, frame(200, {0x10, 0x00, 0x64, 0x00, 0, 0, 0, 0}));
    ASSERT_TRUE(d);
    EXPECT_EQ(value(*d, "SENSOR_SONARS_mux"), 0.0);
    EXPECT_EQ(value(*d, "SENSOR_SONARS_err_count"), 1.0);
    EXPECT_NEAR(value(*d, "SENSOR_SONARS_left"), 10.0, 1e-12);
    EXPECT_FALSE(has(*d, "SENSOR_SONARS_no_filt_left"));
    // Mux 1 selects the no_filt signals instead.
    d = decode_frame(db, frame(200, {0x01, 0x00, 0x64, 0x00, 0, 0, 0, 0}));
    EXPECT_TRUE(has(*d, "SENSOR_SONARS_no_filt_left"));
    EXPECT_FALSE(has(*d, "SENSOR_SONARS_left"));
    // Value labels.
    d = decode_frame(db, frame(100, {0x02}));
    ASSERT_TRUE(d->signals[0].label);
    EXPECT_EQ(*d->signals[0].label, "DRIVER_HEARTBEAT_cmd_REBOOT");
}

TEST(Dbc, HardCasesWorkedOutByHand) {
    const Database db = load("hard_cases.dbc");
    EXPECT_TRUE(db.warnings.empty());
    const auto d = decode_frame(db, frame(0x123, {0x0A, 0xCC, 0xFF, 0x30, 0x50, 0x34, 0x02, 0x80}));
    ASSERT_TRUE(d);
    EXPECT_EQ(value(*d, "MotoCross"), 691.0);
    EXPECT_EQ(value(*d, "MotoSigned"), -16.5);
    EXPECT_NEAR(value(*d, "IntelCross"), 90.29, 1e-9);
    EXPECT_EQ(value(*d, "IntelSigned"), -128.0);
    EXPECT_EQ(db.message("Mixed")->cycle_time_ms, 10.0);
    EXPECT_EQ(db.message("Mixed")->signal("MotoSigned")->comment, "A signed Motorola signal");

    // The 29-bit id, and a float: an 11-bit frame with the same low bits is another message.
    const Message* ext = db.message("Extended");
    ASSERT_TRUE(ext);
    EXPECT_TRUE(ext->extended);
    EXPECT_EQ(ext->id, 0x18FF1234u);
    EXPECT_EQ(ext->cycle_time_ms, 100.0);  // the default
    auto e = decode_frame(db, frame(0x18FF1234u, {0x00, 0x00, 0x48, 0x41, 7, 0, 0, 0}, true));
    ASSERT_TRUE(e);
    EXPECT_EQ(value(*e, "Speed"), 12.5);
    EXPECT_EQ(value(*e, "Flags"), 7.0);
    EXPECT_FALSE(decode_frame(db, frame(0x234, {0, 0, 0, 0, 0, 0, 0, 0})));

    auto p = decode_frame(db, frame(300, {0xC0, 0x02, 0, 0, 0, 0, 0, 0}));
    ASSERT_TRUE(p);
    EXPECT_EQ(value(*p, "Value"), -2.25);

    auto m = decode_frame(db, frame(512, {0x02, 0xF6, 0xFF, 0, 0, 0, 0, 0x07}));
    ASSERT_TRUE(m);
    EXPECT_EQ(value(*m, "Sel"), 2.0);
    EXPECT_NEAR(value(*m, "B"), -1.0, 1e-12);
    EXPECT_EQ(value(*m, "Always"), 7.0);
    EXPECT_FALSE(has(*m, "A"));
    EXPECT_FALSE(db.message("Muxed")->cycle_time_ms);  // its own 0 overrides the default 100

    const Message* fd = db.message("FdBig");
    ASSERT_TRUE(fd);
    EXPECT_TRUE(fd->fd);
    std::vector<std::uint8_t> big(64, 0);
    big[62] = 0xB0;
    big[63] = 0xA9;
    big[60] = 0x12;
    big[61] = 0x34;
    big[0] = 0x0F;
    auto f = decode_frame(db, frame(1024, big));
    ASSERT_TRUE(f);
    EXPECT_EQ(value(*f, "Far"), 2715.0);
    EXPECT_EQ(value(*f, "FarMoto"), 4660.0);
    for (const auto& s : f->signals)
        if (s.signal->name == "Gear") {
            ASSERT_TRUE(s.label);
            EXPECT_EQ(*s.label, "Invalid");
        }
    EXPECT_EQ(std::get<double>(fd->signal("Gear")->attributes.at("GenSigStartValue")), 3.0);
    EXPECT_EQ(db.value_tables.at("Gears").size(), 3u);
    // A classic frame shorter than the message: only the signals inside it decode.
    auto shortf = decode_frame(db, frame(0x123, {0x0A, 0xCC}));
    ASSERT_TRUE(shortf);
    EXPECT_EQ(value(*shortf, "MotoCross"), 691.0);
    EXPECT_FALSE(has(*shortf, "IntelSigned"));
}

TEST(Dbc, EncodeWritesTheHandWorkedBytes) {
    const Database db = load("hard_cases.dbc");
    auto f = encode_message(*db.message("Mixed"),
                            {{"MotoCross", 691}, {"MotoSigned", -16.5}, {"IntelCross", 90.29}, {"IntelSigned", -128}});
    ASSERT_TRUE(f) << f.error().message;
    const std::vector<std::uint8_t> want{0x0A, 0xCC, 0xFF, 0x30, 0x50, 0x34, 0x02, 0x80};
    EXPECT_EQ(std::vector<std::uint8_t>(f->data.begin(), f->data.begin() + f->len), want);
    auto m = encode_message(*db.message("Muxed"), {{"Sel", 2}, {"B", -1.0}, {"Always", 7}});
    ASSERT_TRUE(m);
    EXPECT_EQ(std::vector<std::uint8_t>(m->data.begin(), m->data.begin() + 8),
              (std::vector<std::uint8_t>{0x02, 0xF6, 0xFF, 0, 0, 0, 0, 0x07}));
    // A signal the multiplexor does not select, a value out of range, a value too big for
    // the bits: each an error that names the signal.
    auto wrong = encode_message(*db.message("Muxed"), {{"Sel", 2}, {"A", 5}});
    ASSERT_FALSE(wrong);
    EXPECT_NE(wrong.error().message.find("only when the multiplexor is 1"), std::string::npos);
    auto range = encode_message(*db.message("Mixed"), {{"MotoCross", 1024}});
    ASSERT_FALSE(range);
    EXPECT_NE(range.error().message.find("MotoCross"), std::string::npos);
    EXPECT_NE(range.error().message.find("outside its range"), std::string::npos);
    const Database sl = load("socialledge.dbc");
    auto bits = encode_message(*sl.message("IO_DEBUG"), {{"IO_DEBUG_test_unsigned", 256}});  // [0|0]: no range, 8 bits
    ASSERT_FALSE(bits);
    EXPECT_NE(bits.error().message.find("beyond its 8 unsigned bits"), std::string::npos);
    auto fd = encode_message(*db.message("FdBig"), {{"Far", 2715}, {"FarMoto", 4660}});
    ASSERT_TRUE(fd);
    EXPECT_TRUE(fd->fd);
    EXPECT_EQ(fd->len, 64);
    EXPECT_EQ(fd->data[62], 0xB0);
    EXPECT_EQ(fd->data[63], 0xA9);
    EXPECT_EQ(fd->data[60], 0x12);
    EXPECT_EQ(fd->data[61], 0x34);
}

// Every signal of every database: encoded at its minimum, its maximum and random values in
// between, then decoded, gives the value back (to half a raw step), and leaves every other
// signal's bits alone.
TEST(Dbc, RoundTripEverySignal) {
    std::mt19937_64 rng(7);
    for (const char* file : {"motohawk.dbc", "socialledge.dbc", "hard_cases.dbc"}) {
        const Database db = load(file);
        for (const Message& m : db.messages) {
            for (const Signal& s : m.signals) {
                SCOPED_TRACE(std::string(file) + " " + m.name + "." + s.name);
                // What the bits hold (52 bits of a double at most, for the test's arithmetic),
                // within the DBC's range where it has one: socialledge's MOTOR_CMD_steer says
                // [-5|5] but its 4 signed bits with offset -5 reach only -13..2.
                const int n = static_cast<int>(std::min<std::uint32_t>(s.length, 52));
                const double rlo = s.is_signed ? -std::ldexp(1.0, n - 1) : 0,
                             rhi = s.is_signed ? std::ldexp(1.0, n - 1) - 1 : std::ldexp(1.0, n) - 1;
                double lo = rlo * s.factor + s.offset, hi = rhi * s.factor + s.offset;
                if (lo > hi) std::swap(lo, hi);
                if (s.type != ValueType::integer) lo = -1e6, hi = 1e6;
                if (s.has_range()) lo = std::max(lo, s.min), hi = std::min(hi, s.max);
                std::vector<double> values{lo, hi};
                std::uniform_real_distribution<double> u(lo, hi);
                for (int i = 0; i < 20; ++i) values.push_back(u(rng));
                for (double v : values) {
                    std::map<std::string, double> in{{s.name, v}};
                    if (s.multiplexed) in[m.multiplexor()->name] = static_cast<double>(*s.multiplexed);
                    // Random bytes under the signal: its neighbours must survive.
                    auto bits = encode_value(s, v);
                    ASSERT_TRUE(bits) << bits.error().message << " at " << v;
                    CanFrame f;
                    f.len = static_cast<std::uint8_t>(m.size);
                    for (std::size_t k = 0; k < m.size; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
                    const CanFrame before = f;
                    insert_bits(bit_span(s), {f.data.data(), f.len}, *bits);
                    const double back = physical_value(s, extract_bits(bit_span(s), f.bytes()));
                    const double step = s.type == ValueType::integer ? std::abs(s.factor) / 2 : std::abs(v) * 1e-6;
                    EXPECT_NEAR(back, v, step + 1e-9) << "at " << v;
                    // Bits outside the signal unchanged: clear the signal in both and compare.
                    CanFrame a = f, b = before;
                    insert_bits(bit_span(s), {a.data.data(), a.len}, 0);
                    insert_bits(bit_span(s), {b.data.data(), b.len}, 0);
                    EXPECT_EQ(a, b);
                    auto whole = encode_message(m, in);
                    ASSERT_TRUE(whole) << whole.error().message;
                    const DecodedMessage d = decode_message(m, *whole);
                    EXPECT_NEAR(value(d, s.name), v, step + 1e-9);
                }
            }
        }
    }
}

TEST(Dbc, CompiledDecodeAgreesWithTheSignalDecoder) {
    const Database db = load("hard_cases.dbc");
    std::mt19937 rng(3);
    for (const Message& m : db.messages) {
        const CompiledMessage c(m);
        std::vector<double> out(c.size());
        for (int i = 0; i < 200; ++i) {
            CanFrame f;
            f.len = static_cast<std::uint8_t>(m.size);
            for (std::size_t k = 0; k < m.size; ++k) f.data[k] = static_cast<std::uint8_t>(rng());
            ASSERT_TRUE(c.decode(f.bytes(), out));
            const DecodedMessage d = decode_message(m, f);
            std::size_t j = 0;
            for (const Signal& s : m.signals) {
                if (s.multiplexed) continue;
                const double want = value(d, s.name);
                if (std::isnan(want)) EXPECT_TRUE(std::isnan(out[j]));
                else EXPECT_EQ(out[j], want) << m.name << "." << s.name;
                ++j;
            }
        }
    }
}

TEST(Dbc, MalformedInputNamesLineAndColumn) {
    auto bad_order = parse_dbc("BO_ 1 Foo: 8 X\n SG_ S : 0|8@2+ (1,0) [0|0] \"\" X\n", "bad.dbc");
    ASSERT_FALSE(bad_order);
    EXPECT_EQ(bad_order.error().message.rfind("bad.dbc:2:14: expected the byte order", 0), 0u)
        << bad_order.error().message;
    auto unclosed = parse_dbc("VERSION \"1.0\n", "u.dbc");
    ASSERT_FALSE(unclosed);
    EXPECT_EQ(unclosed.error().message.rfind("u.dbc:1:9: string not closed", 0), 0u) << unclosed.error().message;
    auto no_colon = parse_dbc("VERSION \"\"\nBO_ 5 Foo 8 X\n", "c.dbc");
    ASSERT_FALSE(no_colon);
    EXPECT_EQ(no_colon.error().message, "c.dbc:2:11: expected ':', found '8'");
    auto too_long = parse_dbc("BO_ 5 Foo: 2 X\n SG_ S : 8|9@1+ (1,0) [0|0] \"\" X\n", "l.dbc");
    ASSERT_FALSE(too_long);
    EXPECT_NE(too_long.error().message.find("does not fit in Foo's 2 bytes"), std::string::npos);
    auto moto_out = parse_dbc("BO_ 5 Foo: 1 X\n SG_ S : 3|5@0+ (1,0) [0|0] \"\" X\n", "m.dbc");
    ASSERT_FALSE(moto_out);  // msb bit 3, 5 bits downwards: bits 3..0 then byte 1
    auto big_id = parse_dbc("BO_ 4096 Foo: 1 X\n", "i.dbc");
    ASSERT_FALSE(big_id);
    EXPECT_NE(big_id.error().message.find("over 0x7FF without the extended flag"), std::string::npos);
    auto bad_float = parse_dbc("BO_ 5 Foo: 8 X\n SG_ S : 0|16@1+ (1,0) [0|0] \"\" X\nSIG_VALTYPE_ 5 S : 1;\n", "f.dbc");
    ASSERT_FALSE(bad_float);
    EXPECT_NE(bad_float.error().message.find("needs 32"), std::string::npos);
    auto stray = parse_dbc("BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n$\n", "s.dbc");
    ASSERT_FALSE(stray);
    EXPECT_EQ(stray.error().message, "s.dbc:3:1: unexpected character '$'");
}

TEST(Dbc, UnknownSectionsAreSkippedNotFatal) {
    auto db = parse_dbc(
        "VERSION \"\"\nBO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n"
        "EV_ Env: 0 [0|1] \"\" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;\n"
        "SOMETHING_NEW_ 1 2 \"three\";\nSIG_GROUP_ 5 G 1 : S;\nBO_TX_BU_ 5 : X,Y;\n"
        "CM_ SG_ 5 S \"kept\";\n",
        "u.dbc");
    ASSERT_TRUE(db) << db.error().message;
    EXPECT_EQ(db->messages[0].signals[0].comment, "kept");
    ASSERT_EQ(db->warnings.size(), 1u);
    EXPECT_EQ(db->warnings[0], "u.dbc:5:1: SOMETHING_NEW_ skipped");
}

// An ENUM attribute's value outside its labels (negative, too large) stays a number.
TEST(Dbc, EnumAttributeValuesOutsideTheLabelsStayNumbers) {
    auto db = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n"
        "BA_DEF_ BO_ \"Kind\" ENUM \"a\",\"b\";\nBA_ \"Kind\" BO_ 5 -4;\n",
        "e.dbc");
    ASSERT_TRUE(db) << db.error().message;
    EXPECT_EQ(std::get<double>(db->messages[0].attributes.at("Kind")), -4.0);
    auto ok = parse_dbc("BO_ 5 Foo: 8 X\nBA_DEF_ BO_ \"Kind\" ENUM \"a\",\"b\";\nBA_ \"Kind\" BO_ 5 1;\n", "e.dbc");
    ASSERT_TRUE(ok);
    EXPECT_EQ(std::get<std::string>(ok->messages[0].attributes.at("Kind")), "b");
}

namespace {

// 64-bit signals in both byte orders and each of cantools' conversions (database/conversion.py).
const char* kWide =
    "BO_ 100 Big: 8 X\n"
    " SG_ U64 : 0|64@1+ (1,0) [0|0] \"\" X\n"
    "BO_ 101 BigSigned: 8 X\n"
    " SG_ S64 : 0|64@1- (1,0) [0|0] \"\" X\n"
    "BO_ 102 Scaled: 8 X\n"
    " SG_ U64x : 0|64@1+ (2,-5) [0|0] \"\" X\n"
    "BO_ 103 Huge: 8 X\n"
    " SG_ H : 0|64@1+ (1e20,0) [0|0] \"\" X\n"
    "BO_ 104 Halved: 8 X\n"
    " SG_ F : 0|64@1+ (0.5,0) [0|0] \"\" X\n"
    "BO_ 105 Moto64: 8 X\n"
    " SG_ M : 7|64@0+ (1,0) [0|0] \"\" X\n"
    "BO_ 106 IntTimesInt: 8 X\n"
    " SG_ P : 0|54@1+ (3,0.5) [0|0] \"\" X\n"
    "BO_ 107 Float32: 4 X\n"
    " SG_ G : 0|32@1- (1,0) [0|0] \"\" X\n"
    "VAL_ 100 U64 18446744073709551615 \"Max\" -1 \"MinusOne\" ;\n"
    "VAL_ 101 S64 -1 \"MinusOne\" 18446744073709551615 \"Max\" ;\n"
    "VAL_ 107 G 1 \"One\" ;\n"
    "SIG_VALTYPE_ 107 G : 1;\n";

Database wide() {
    auto db = parse_dbc(kWide, "wide.dbc");
    EXPECT_TRUE(db) << db.error().message;
    return db ? std::move(*db) : Database{};
}

DecodedSignal only(const DecodedMessage& d) {
    EXPECT_EQ(d.signals.size(), 1u);
    return d.signals.empty() ? DecodedSignal{} : d.signals[0];
}

}  // namespace

// Raw values at and above 2^63 are exact integers, as cantools prints them (Python ints);
// every expected number is Python's: 0xDEADBEEFDEADBEEF = 16045690984833335023, minus 2^64
// signed, 2 v - 5, v * int(1e20), repr(v * 0.5), repr((2^53 + 1) * 3 + 0.5) with the product an int.
TEST(Dbc, SixtyFourBitSignalsAreExactAsCantoolsPrintsThem) {
    const Database db = wide();
    const std::vector<std::uint8_t> le{0xEF, 0xBE, 0xAD, 0xDE, 0xEF, 0xBE, 0xAD, 0xDE};
    auto text = [&](std::uint32_t id, const std::vector<std::uint8_t>& bytes) {
        const DecodedSignal s = only(decode_message(*db.message(id, false), frame(id, bytes)));
        return physical_text(*s.signal, s.bits);
    };
    EXPECT_EQ(text(100, le), "16045690984833335023");
    EXPECT_EQ(text(101, le), "-2401053088876216593");
    EXPECT_EQ(text(102, le), "32091381969666670041");
    EXPECT_EQ(text(103, le), "1604569098483333502300000000000000000000");
    EXPECT_EQ(text(104, le), "8.022845492416668e+18");
    EXPECT_EQ(text(105, {0xDE, 0xAD, 0xBE, 0xEF, 0xDE, 0xAD, 0xBE, 0xEF}), "16045690984833335023");
    EXPECT_EQ(text(100, std::vector<std::uint8_t>(8, 0xFF)), "18446744073709551615");
    EXPECT_EQ(text(101, std::vector<std::uint8_t>(8, 0xFF)), "-1");
    EXPECT_EQ(text(101, {0, 0, 0, 0, 0, 0, 0, 0x80}), "-9223372036854775808");
    // 2^53 + 1 in 54 bits: cantools multiplies the ints exactly, then adds 0.5 as floats.
    EXPECT_EQ(text(106, {0x01, 0, 0, 0, 0, 0, 0x20, 0}), "2.702159776422298e+16");
    const DecodedSignal u = only(decode_message(*db.message(100, false), frame(100, le)));
    EXPECT_TRUE(u.raw == static_cast<RawInt>(0xDEADBEEFDEADBEEFull));
    EXPECT_EQ(u.value, 16045690984833335023.0);
    // The compiled decoder sign-extends 64-bit signals too.
    const CompiledMessage c(*db.message(101, false));
    double out = 0;
    ASSERT_TRUE(c.decode(le, {&out, 1}));
    EXPECT_EQ(out, -2401053088876216593.0);
}

// Labels match the exact raw value (cantools' dict of choices): all ones is 2^64 - 1 for an
// unsigned signal and -1 for a signed one; a float's raw value finds the integer it equals.
TEST(Dbc, LabelsMatchTheExactRawValue) {
    const Database db = wide();
    const std::vector<std::uint8_t> ones(8, 0xFF);
    const DecodedSignal u = only(decode_message(*db.message(100, false), frame(100, ones)));
    ASSERT_TRUE(u.label);
    EXPECT_EQ(*u.label, "Max");
    const DecodedSignal s = only(decode_message(*db.message(101, false), frame(101, ones)));
    ASSERT_TRUE(s.label);
    EXPECT_EQ(*s.label, "MinusOne");
    const DecodedSignal g =
        only(decode_message(*db.message(107, false), frame(107, {0x00, 0x00, 0x80, 0x3F})));  // 1.0f
    ASSERT_TRUE(g.label);
    EXPECT_EQ(*g.label, "One");
    EXPECT_EQ(physical_text(*g.signal, g.bits), "1.0");
}

// Python's repr(), value by value as python3 prints them.
TEST(Dbc, FloatsArePrintedAsPythonsRepr) {
    const std::pair<double, const char*> cases[] = {
        {1e16, "1e+16"},
        {1e15, "1000000000000000.0"},
        {0.0001, "0.0001"},
        {0.00001, "1e-05"},
        {12.5, "12.5"},
        {-0.0, "-0.0"},
        {1.5e-7, "1.5e-07"},
        {123456789.123, "123456789.123"},
        {std::ldexp(1.0, 70), "1.1805916207174113e+21"},
        {0.1 + 0.2, "0.30000000000000004"},
        {5e-324, "5e-324"},
        {1.7976931348623157e308, "1.7976931348623157e+308"},
        {100.0, "100.0"},
        {NAN, "nan"},
        {-INFINITY, "-inf"},
    };
    for (const auto& [v, want] : cases) EXPECT_EQ(python_float_text(v), want) << want;
}

// The encoder near and past what 64 bits hold, with NaN, infinities and huge values, rounding
// halves to even as Python's round() (cantools' encode); a float signal takes what
// struct.pack('f') takes.
TEST(Dbc, EncodingTheEdgesOfSixtyFourBitsAndFloats) {
    const Database db = wide();
    const Signal& u = *db.message(100, false)->signal("U64");
    const Signal& s = *db.message(101, false)->signal("S64");
    const Signal& g = *db.message(107, false)->signal("G");
    auto bits = [](const Signal& sig, double v) { return encode_value(sig, v); };
    // 2^64 - 1 is 2^64 as a double: past the top. The largest double below is 2^64 - 2048.
    auto top = bits(u, 18446744073709551615.0);
    ASSERT_FALSE(top);
    EXPECT_NE(top.error().message.find("beyond its 64 unsigned bits (0 to 18446744073709551615)"), std::string::npos)
        << top.error().message;
    auto below = bits(u, 18446744073709549568.0);
    ASSERT_TRUE(below) << below.error().message;
    EXPECT_EQ(*below, 0xFFFFFFFFFFFFF800ull);
    EXPECT_FALSE(bits(u, -1.0));
    auto most_negative = bits(s, -9223372036854775808.0);
    ASSERT_TRUE(most_negative);
    EXPECT_EQ(*most_negative, 0x8000000000000000ull);
    auto past = bits(s, 9223372036854775808.0);
    ASSERT_FALSE(past);
    EXPECT_NE(past.error().message.find("(-9223372036854775808 to 9223372036854775807)"), std::string::npos);
    for (double v : {static_cast<double>(NAN), static_cast<double>(INFINITY), -1e300, 1e300})
        EXPECT_FALSE(bits(u, v)) << v;
    EXPECT_NE(bits(u, NAN).error().message.find("not a finite number"), std::string::npos);
    // Halves to even: 2.5 -> 2, 3.5 -> 4, -2.5 -> -2 (Python's round).
    EXPECT_EQ(*bits(u, 2.5), 2u);
    EXPECT_EQ(*bits(u, 3.5), 4u);
    EXPECT_EQ(*bits(s, -2.5), static_cast<std::uint64_t>(-2));
    // A 32-bit float: FLT_MAX and infinity pack, 3.4028236e38 does not (struct.pack raises).
    EXPECT_EQ(*bits(g, 3.4028235e38), 0x7F7FFFFFu);
    EXPECT_EQ(*bits(g, INFINITY), 0x7F800000u);
    auto too_big = bits(g, 3.4028236e38);
    ASSERT_FALSE(too_big);
    EXPECT_NE(too_big.error().message.find("beyond a 32-bit float"), std::string::npos);
}

// What cantools refuses (two signals of one name: "The signals S and S are overlapping" in its
// strict load) or keeps silently is an error or a warning here, never a silent loss.
TEST(Dbc, DefinitionsThatWouldHideOthersAreErrors) {
    auto twice = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ Speed : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ Speed : 8|8@1+ (1,0) [0|0] \"\" X\n", "d.dbc");
    ASSERT_FALSE(twice);
    EXPECT_EQ(twice.error().message,
              "d.dbc:3:2: signal Speed is defined twice in message Foo, first at line 2: rename one (a decoded "
              "message has one value per name)");
    auto same_mux = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ M M : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ A m1 : 8|8@1+ (1,0) [0|0] \"\" X\n"
        " SG_ A m1 : 16|8@1+ (1,0) [0|0] \"\" X\n",
        "d.dbc");
    ASSERT_FALSE(same_mux);
    auto ids = parse_dbc("BO_ 5 Foo: 8 X\nBO_ 5 Bar: 8 X\n", "i.dbc");
    ASSERT_FALSE(ids);
    EXPECT_NE(ids.error().message.find("message id 5 (Bar) is defined twice, first at line 1 (Foo)"),
              std::string::npos);
    auto huge_mux = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ M M : 0|8@1+ (1,0) [0|0] \"\" X\n"
        " SG_ A m99999999999999999999 : 8|8@1+ (1,0) [0|0] \"\" X\n",
        "h.dbc");
    ASSERT_FALSE(huge_mux);  // read as m0 before: from_chars' overflow was not checked
    EXPECT_NE(huge_mux.error().message.find("h.dbc:3:8: expected a multiplexer value"), std::string::npos)
        << huge_mux.error().message;
}

// Which signals of one name can share a frame: one not multiplexed shares it with every other
// of the name, two under one multiplexer value share theirs; the error names the earliest it
// clashes with.
TEST(Dbc, SignalNamesClashWhereTheyShareAFrame) {
    auto clash = [](const std::string& signals) {
        auto db = parse_dbc("BO_ 5 Foo: 8 X\n SG_ M M : 0|8@1+ (1,0) [0|0] \"\" X\n" + signals, "c.dbc");
        return db ? std::string() : db.error().message;
    };
    const std::string a0 = " SG_ A m0 : 8|8@1+ (1,0) [0|0] \"\" X\n", a1 = " SG_ A m1 : 16|8@1+ (1,0) [0|0] \"\" X\n",
                      a = " SG_ A : 24|8@1+ (1,0) [0|0] \"\" X\n";
    EXPECT_EQ(clash(a0 + a1), "");
    EXPECT_EQ(clash(a0 + a1 + a1),
              "c.dbc:5:2: signal A is defined twice in message Foo, first at line 4: rename one "
              "(a decoded message has one value per name)");
    EXPECT_NE(clash(a0 + a1 + a).find("c.dbc:5:2: signal A is defined twice in message Foo, first at line 3"),
              std::string::npos);  // the plain one clashes with both, the first named
    EXPECT_NE(clash(a + a0 + a1).find("c.dbc:4:2: signal A is defined twice in message Foo, first at line 3"),
              std::string::npos);
    EXPECT_NE(clash(a0 + a + a1).find("c.dbc:4:2: signal A is defined twice in message Foo, first at line 3"),
              std::string::npos);
}

// Two messages of one name and different ids: cantools warns ("Overwriting message 'Foo' with
// 'Foo' in the name to message dictionary") and decodes both by frame id, its
// get_message_by_name giving the later. So here, with a warning naming both.
TEST(Dbc, TwoMessagesOfOneNameBothDecodeByTheirIds) {
    auto db = parse_dbc(
        "BO_ 5 Foo: 1 X\n SG_ A : 0|8@1+ (1,0) [0|0] \"\" X\n"
        "BO_ 2147483654 Foo: 1 X\n SG_ B : 0|8@1+ (2,0) [0|0] \"\" X\n",
        "n.dbc");
    ASSERT_TRUE(db) << db.error().message;
    ASSERT_EQ(db->messages.size(), 2u);
    ASSERT_EQ(db->warnings.size(), 1u);
    EXPECT_EQ(db->warnings[0],
              "n.dbc:3:1: message name Foo is defined again (id 2147483654), before at line 1 (id 5); "
              "both decode by their ids, and the name means this later one");
    EXPECT_EQ(value(decode_message(*db->message(5, false), frame(5, {7})), "A"), 7);
    EXPECT_EQ(value(decode_message(*db->message(6, true), frame(6, {7}, true)), "B"), 14);  // factor 2
    EXPECT_EQ(db->message("Foo"), db->message(6, true));
    // CM_ and BA_ still find each by its id.
    auto cm = parse_dbc("BO_ 5 Foo: 1 X\nBO_ 6 Foo: 1 X\nCM_ BO_ 5 \"five\";\nCM_ BO_ 6 \"six\";\n", "c.dbc");
    ASSERT_TRUE(cm) << cm.error().message;
    EXPECT_EQ(cm->message(5, false)->comment, "five");
    EXPECT_EQ(cm->message(6, false)->comment, "six");
}

// The same name under different multiplexer values never shares a frame (CANdb++ and
// cantools accept it): each decodes under its own value, encodes by the value sent, and a
// CM_ or VAL_ for the name applies to both, as cantools applies it.
TEST(Dbc, OneNameUnderTwoMultiplexerValues) {
    auto db = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ M M : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ T m0 : 8|8@1+ (1,0) [0|0] \"\" X\n"
        " SG_ T m1 : 16|8@1+ (2,0) [0|0] \"\" X\nCM_ SG_ 5 T \"time\";\nVAL_ 5 T 4 \"Four\" ;\n",
        "m.dbc");
    ASSERT_TRUE(db) << db.error().message;
    const Message& m = db->messages[0];
    EXPECT_EQ(m.signals[1].comment, "time");
    EXPECT_EQ(m.signals[2].comment, "time");
    EXPECT_EQ(m.signals[2].labels.size(), 1u);
    EXPECT_EQ(value(decode_message(m, frame(5, {0, 7, 9, 0, 0, 0, 0, 0})), "T"), 7);
    EXPECT_EQ(value(decode_message(m, frame(5, {1, 7, 9, 0, 0, 0, 0, 0})), "T"), 18);
    auto f = encode_message(m, {{"M", 1}, {"T", 8}});
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_EQ(f->data[1], 0);
    EXPECT_EQ(f->data[2], 4);  // 8 / 2 in the m1 signal's byte
}

// Silent replacements become warnings (the later definition is kept, as cantools keeps it).
TEST(Dbc, RedefinitionsThatCantoolsKeepsAreWarnings) {
    auto db = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ N m300 : 8|8@1+ (1,0) [0|0] \"\" X\n"
        " SG_ K M : 16|8@1+ (1,0) [0|0] \"\" X\n"
        "VAL_TABLE_ T 0 \"a\" ;\nVAL_TABLE_ T 1 \"b\" ;\n"
        "VAL_ 5 S 0 \"Zero\" 0 \"Nought\" ;\nVAL_ 5 S 1 \"One\" ;\n"
        "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 0;\nBA_ \"GenMsgCycleTime\" BO_ 5 1e300;\n",
        "w.dbc");
    ASSERT_TRUE(db) << db.error().message;
    const Signal& s = db->messages[0].signals[0];
    ASSERT_EQ(s.labels.size(), 1u);
    EXPECT_EQ(s.labels[0].label, "One");
    EXPECT_EQ(db->value_tables.at("T")[0].label, "b");
    EXPECT_FALSE(db->messages[0].cycle_time_ms);  // 1e300 ms would overflow the nanoseconds
    auto warned = [&](const char* part) {
        for (const auto& w : db->warnings)
            if (w.find(part) != std::string::npos) return true;
        return false;
    };
    EXPECT_TRUE(warned("w.dbc:7:19: value 0 is labelled twice (\"Zero\", then \"Nought\"); the later label is kept"));
    EXPECT_TRUE(warned("w.dbc:6:12: VAL_TABLE_ T is defined again"));
    EXPECT_TRUE(warned("w.dbc:8:6: VAL_ for signal S of message 5 again"));
    EXPECT_TRUE(warned("w.dbc:1:1: GenMsgCycleTime of Foo is over a day (1e+300 ms); ignored"));
    EXPECT_TRUE(warned("signal N is sent when K is 300, which its 8 bits cannot hold"));
    // Labels stay in the order of their last definitions: 1, then 0 given again.
    auto order = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" X\nVAL_ 5 S 0 \"a\" 1 \"b\" 0 \"c\" 2 \"d\" ;\n", "o.dbc");
    ASSERT_TRUE(order) << order.error().message;
    const auto& l = order->messages[0].signals[0].labels;
    ASSERT_EQ(l.size(), 3u);
    EXPECT_EQ(l[0].label, "b");
    EXPECT_EQ(l[1].label, "c");
    EXPECT_EQ(l[2].label, "d");
}

// cantools reads DBC files as Windows-1252 (CANdb++'s code page): a file that is not UTF-8 is
// read so, its strings held in UTF-8 ("\xb0" is U+00B0, "\x80" U+20AC), with a warning; a
// UTF-8 file is taken as it is. Columns in errors stay the file's bytes.
TEST(Dbc, AFileThatIsNotUtf8IsReadAsWindows1252) {
    auto db = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\xb0"
        "C\" X\nVAL_ 5 S 1 \"gr\xfcn\" 2 \"\x80\" ;\n",
        "l.dbc");
    ASSERT_TRUE(db) << db.error().message;
    const Signal& s = db->messages[0].signals[0];
    EXPECT_EQ(s.unit,
              "\xc2\xb0"
              "C");
    EXPECT_EQ(s.labels[0].label, "gr\xc3\xbcn");
    EXPECT_EQ(s.labels[1].label, "\xe2\x82\xac");
    ASSERT_EQ(db->warnings.size(), 1u);
    EXPECT_EQ(db->warnings[0], "l.dbc: not UTF-8; read as Windows-1252, as cantools reads DBC files");
    auto utf8 = parse_dbc(
        "BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\xc2\xb0"
        "C\" X\n",
        "u.dbc");
    ASSERT_TRUE(utf8);
    EXPECT_EQ(utf8->messages[0].signals[0].unit,
              "\xc2\xb0"
              "C");
    EXPECT_TRUE(utf8->warnings.empty());
    auto bad = parse_dbc("BO_ 5 Foo: 8 X\n SG_ S : 0|8@1+ (1,0) [0|0] \"\xb0\" X\n SG_ T : 0|8@2+ (1,0) [0|0] \"\" X\n",
                         "b.dbc");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().message.rfind("b.dbc:3:14: expected the byte order", 0), 0u) << bad.error().message;
}
