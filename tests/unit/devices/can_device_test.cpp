// The CAN driver on the simulated bus (no kernel): the example wheel's description
// (examples/can/wheel.json) mapping frames whose bytes are worked out by hand, the stale and
// recover rule, output cycle times, filters and error frames.
#include <gtest/gtest.h>

#include <fstream>

#include "base/clock.h"
#include "devices/can/can_device.h"
#include "devices/can/socketcan.h"
#include "sims/devices/simulated_can_bus.h"
#include "tests/support/process.h"

using namespace vergence;
using namespace vergence::devices;
using namespace vergence::devices::can;

namespace {

CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> bytes) {
    CanFrame f;
    f.id = id;
    f.len = static_cast<std::uint8_t>(bytes.size());
    std::copy(bytes.begin(), bytes.end(), f.data.begin());
    return f;
}

// WheelState: SteeringAngle -45.0 deg = raw -450 = 0xFE3E (bytes 3E FE), SteeringRate 0,
// PaddleRight (bit 33: byte 4 bit 1), Mode 2 "Track" (bits 36..37: byte 4 bits 4..5) -> 0x22.
const std::vector<std::uint8_t> kWheel{0x3E, 0xFE, 0x00, 0x00, 0x22, 0x00, 0x00, 0x00};
// Pedals, Motorola: Throttle 50.0 % = raw 500 = 0b01111101'00: byte 0 = 0x7D, byte 1 bits 7..6 = 00;
// Brake 25.0 % = raw 250 = 0b001111'1010: byte 2 bits 5..0 = 0x0F, byte 3 bits 7..4 = 0xA.
const std::vector<std::uint8_t> kPedals{0x7D, 0x00, 0x0F, 0xA0, 0x00, 0x00, 0x00, 0x00};

struct Bench {
    VirtualClock clock{0};
    sims::SimulatedCanBus bus{"vcan0", clock};
    std::unique_ptr<CanTransport> peer = bus.connect();
    std::unique_ptr<Device> device;
    std::vector<Sample> samples;

    Bench() : Bench(load_can_device(test::source_dir() + "/examples/can/wheel.json")) {}
    explicit Bench(Result<CanDeviceConfig> config) {
        EXPECT_TRUE(config) << config.error().message;
        if (!config) return;
        CanDriver driver(std::move(*config), clock);
        auto d = driver.open(driver.config().descriptor(), [&] {
            Transport t;
            t.can = bus.connect();
            return t;
        }());
        EXPECT_TRUE(d) << d.error().message;
        device = std::move(*d);
    }
    // Reads everything pending at the current time, keeping the samples.
    void pump() {
        while (true) {
            auto r = device->read_input(0);
            ASSERT_TRUE(r);
            if (!*r) break;
        }
        Sample s;
        while (device->ring().pop(s)) samples.push_back(s);
    }
    std::optional<double> last(const std::string& channel) const {
        std::optional<double> v;
        for (const Sample& s : samples)
            if (device->channels()[s.channel].name == channel) v = s.value;
        return v;
    }
};

}  // namespace

TEST(CanDevice, TheExampleWheelMapsHandWorkedFrames) {
    Bench b;
    std::vector<std::string> names;
    for (const auto& c : b.device->channels()) names.push_back(c.name);
    EXPECT_EQ(names, (std::vector<std::string>{"steering", "throttle", "brake", "button 1", "button 3", "track mode",
                                               "frame"}));
    ASSERT_TRUE(b.peer->write(frame(0x100, kWheel)));
    ASSERT_TRUE(b.peer->write(frame(0x101, kPedals)));
    b.pump();
    // Steering -45 of [-450, 450] onto [-1, 1]: (-45 + 450) / 900 * 2 - 1 = -0.1.
    EXPECT_NEAR(*b.last("steering"), -0.1, 1e-12);
    EXPECT_NEAR(*b.last("throttle"), 0.5, 1e-12);
    EXPECT_NEAR(*b.last("brake"), 0.25, 1e-12);
    EXPECT_EQ(*b.last("button 1"), 1.0);
    EXPECT_EQ(*b.last("button 3"), 0.0);
    EXPECT_EQ(*b.last("track mode"), 1.0);  // "value": "Track" is raw 2
    // The raw channel carries each frame: its id (with flags, little-endian), then the data.
    int raw = 0;
    for (const Sample& s : b.samples)
        if (s.kind == ChannelKind::raw) {
            ++raw;
            EXPECT_EQ(s.raw.size, 12);
        }
    EXPECT_EQ(raw, 2);
}

TEST(CanDevice, OnlyTheMappedIdsPassTheFilters) {
    Bench b;
    ASSERT_TRUE(b.peer->write(frame(0x300, {1, 2, 3})));
    ASSERT_TRUE(b.peer->write(frame(0x102, {1, 2, 3})));
    CanFrame ext = frame(0x100, kWheel);
    ext.extended = true;  // the same low bits as WheelState, but a 29-bit id: another message
    ASSERT_TRUE(b.peer->write(ext));
    b.pump();
    EXPECT_TRUE(b.samples.empty());
}

TEST(CanDevice, StaleAfterThreeCycleTimesAndRecovers) {
    Bench b;
    // WheelState and Pedals both every 10 ms: stale after 30 ms without one.
    for (int ms = 0; ms <= 30; ms += 10) {
        b.clock.set(ms * kNanosPerMilli);
        ASSERT_TRUE(b.peer->write(frame(0x100, kWheel)));
        ASSERT_TRUE(b.peer->write(frame(0x101, kPedals)));
        b.pump();
        EXPECT_EQ(b.device->status(), "") << ms;
    }
    // The pedals stop at 30 ms; the wheel goes on.
    b.clock.set(60 * kNanosPerMilli);
    ASSERT_TRUE(b.peer->write(frame(0x100, kWheel)));
    b.pump();
    EXPECT_EQ(b.device->status(), "");  // 30 ms since the last pedals: not more than three cycles
    b.clock.set(60 * kNanosPerMilli + 1);
    b.pump();
    EXPECT_EQ(b.device->status(), "stale: no Pedals for more than 30 ms");
    b.clock.set(75 * kNanosPerMilli);
    ASSERT_TRUE(b.peer->write(frame(0x101, kPedals)));
    b.pump();
    EXPECT_EQ(b.device->status(), "");
    const auto w = b.device->take_warnings();
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(w[0], "stale: no Pedals for more than 30 ms");
    EXPECT_EQ(w[1], "recovered (was stale: no Pedals for more than 30 ms)");
}

TEST(CanDevice, OutputsGoOutAtTheirCycleTime) {
    Bench b;
    auto outs = b.device->outputs();
    ASSERT_EQ(outs.size(), 1u);
    EXPECT_EQ(outs[0].name, "torque");
    EXPECT_EQ(outs[0].unit, "Nm");
    EXPECT_EQ(outs[0].min, -20);
    EXPECT_EQ(outs[0].max, 20);
    ASSERT_TRUE(b.device->set_output("torque", 2.5));
    auto over = b.device->set_output("torque", 25);
    ASSERT_FALSE(over);
    EXPECT_NE(over.error().message.find("outside its range [-20, 20] Nm"), std::string::npos) << over.error().message;
    EXPECT_FALSE(b.device->set_output("spring", 1));  // not an output
    std::vector<CanFrame> seen;
    for (int ms = 0; ms < 200; ++ms) {
        b.clock.set(ms * kNanosPerMilli);
        b.pump();
        while (auto f = b.peer->read(0)) {
            ASSERT_TRUE(f);
            if (!*f) break;
            seen.push_back(**f);
        }
    }
    // ForceFeedback's GenMsgCycleTime is 20 ms: at 0, 20, ..., 180 ms.
    ASSERT_EQ(seen.size(), 10u);
    for (std::size_t i = 0; i < seen.size(); ++i) {
        EXPECT_EQ(seen[i].arrival, static_cast<Time>(i) * 20 * kNanosPerMilli);
        EXPECT_EQ(seen[i].id, 0x200u);
        ASSERT_EQ(seen[i].len, 4);
        // Torque 2.5 Nm = raw 250 = FA 00; Spring at its GenSigStartValue 30 = 0x1E.
        EXPECT_EQ(seen[i].data[0], 0xFA);
        EXPECT_EQ(seen[i].data[1], 0x00);
        EXPECT_EQ(seen[i].data[2], 0x1E);
        EXPECT_EQ(seen[i].data[3], 0x00);
    }
}

TEST(CanDevice, ErrorFramesBecomeTheDeviceStatus) {
    Bench b;
    CanFrame busoff;
    busoff.error = true;
    busoff.id = 0x040;  // CAN_ERR_BUSOFF
    busoff.len = 8;
    ASSERT_TRUE(b.peer->write(busoff));
    b.pump();
    EXPECT_EQ(b.device->status(), "bus-off");
    CanFrame active = busoff;
    active.id = 0x004;  // CAN_ERR_CRTL, data[1] = CAN_ERR_CRTL_ACTIVE
    active.data[1] = 0x40;
    ASSERT_TRUE(b.peer->write(active));
    CanFrame lost = busoff;
    lost.id = 0x002;  // CAN_ERR_LOSTARB at bit 5
    lost.data[0] = 5;
    ASSERT_TRUE(b.peer->write(lost));
    b.pump();
    EXPECT_EQ(b.device->status(), "");
    const auto w = b.device->take_warnings();
    ASSERT_EQ(w.size(), 3u);
    EXPECT_EQ(w[0], "bus-off");
    EXPECT_EQ(w[1], "recovered (was bus-off)");
    EXPECT_EQ(w[2], "CAN error frame: lost arbitration at bit 5");
}

TEST(CanDevice, DescriptionErrorsNameTheEntry) {
    const std::string dir = test::source_dir() + "/examples/can/";
    auto bad = parse_can_device(R"({"name": "w", "interface": "vcan0", "dbc": "wheel.dbc",
        "axes": [{"channel": "s", "signal": "NoSuchSignal", "range": [0, 1]}]})",
                                dir + "x.json");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().message, dir + "x.json: axes[0].signal: the DBC has no signal NoSuchSignal");
    auto dup = parse_can_device(R"({"name": "w", "interface": "vcan0", "dbc": "wheel.dbc",
        "buttons": [{"channel": "b", "signal": "PaddleLeft", "threshold": 1},
                    {"channel": "b", "signal": "PaddleRight", "threshold": 1}]})",
                                dir + "x.json");
    ASSERT_FALSE(dup);
    EXPECT_NE(dup.error().message.find("buttons[1].channel: \"b\" is used twice"), std::string::npos);
    auto label = parse_can_device(R"({"name": "w", "interface": "vcan0", "dbc": "wheel.dbc",
        "buttons": [{"channel": "b", "signal": "Mode", "value": "Drift"}]})",
                                  dir + "x.json");
    ASSERT_FALSE(label);
    EXPECT_NE(label.error().message.find("has no value labelled Drift"), std::string::npos);
    auto nodbc =
        parse_can_device(R"({"name": "w", "interface": "vcan0", "dbc": "missing.dbc", "axes": []})", dir + "x.json");
    ASSERT_FALSE(nodbc);
    EXPECT_NE(nodbc.error().message.find("missing.dbc"), std::string::npos);
    auto json = parse_can_device("{\"name\": ", dir + "x.json");
    ASSERT_FALSE(json);
    EXPECT_NE(json.error().message.find("not valid JSON"), std::string::npos);
}

// On a machine without CAN in its kernel (this project's CI) or without the interface, the
// error says what to do.
TEST(SocketCan, OpeningWithoutTheInterfaceSaysWhatToDo) {
    SteadyClock clock;
    auto t = SocketCanTransport::open("vgnone0", clock);
    ASSERT_FALSE(t);
    const std::string& m = t.error().message;
    const bool no_can = m ==
                        "this kernel has no CAN sockets (Address family not supported by protocol): load them with "
                        "`modprobe can-raw`; for testing without hardware also `modprobe vcan`";
    const bool no_iface = m.rfind("no CAN interface vgnone0 (`ip link show` lists them", 0) == 0;
    EXPECT_TRUE(no_can || no_iface) << m;
}

namespace {

// A description and its DBC written to a scratch folder, parsed as a file there would be.
Result<CanDeviceConfig> describe(const std::string& name, const std::string& json, const std::string& dbc) {
    const std::string dir = test::scratch_dir("can_device_" + name);
    std::ofstream(dir + "/d.dbc") << dbc;
    return parse_can_device(json, dir + "/d.json");
}

std::string error_of(const Result<CanDeviceConfig>& r) { return r ? std::string("(parsed)") : r.error().message; }

const char* kWideDbc =
    "BO_ 100 Big: 8 X\n SG_ U64 : 0|64@1+ (1,0) [0|0] \"\" X\n"
    "BO_ 101 Out: 2 X\n SG_ Level : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ Spare : 8|8@1+ (1,0) [0|0] \"\" X\n"
    "BO_ 102 Muxed: 8 X\n SG_ M M : 0|8@1+ (1,0) [0|0] \"\" X\n SG_ T m0 : 8|8@1+ (1,0) [0|0] \"\" X\n"
    " SG_ T m1 : 16|8@1+ (1,0) [0|0] \"\" X\n"
    "BA_DEF_ SG_ \"GenSigStartValue\" INT 0 0;\nBA_ \"GenSigStartValue\" SG_ 101 Spare 1e300;\n";

}  // namespace

// The description is JSON from outside: its nesting is checked before the parse, a number
// past a double is an error (nlohmann throws out_of_range for 1e999, which escaped as an
// uncaught exception), and every number is checked for what it is used as.
TEST(CanDevice, DescriptionNumbersAndNestingAreChecked) {
    const std::string dir = test::source_dir() + "/examples/can/";
    const std::string head = R"({"name": "w", "interface": "vcan0", "dbc": "wheel.dbc", )";
    auto deep =
        parse_can_device(head + "\"axes\": " + std::string(30000, '[') + std::string(30000, ']') + "}", dir + "x.json");
    EXPECT_NE(error_of(deep).find("x.json:1:"), std::string::npos) << error_of(deep);
    EXPECT_NE(error_of(deep).find("JSON nested deeper than 256 levels"), std::string::npos) << error_of(deep);
    auto huge = parse_can_device(
        head + R"("axes": [{"channel": "s", "signal": "SteeringAngle", "range": [0, 1e999]}]})", dir + "x.json");
    EXPECT_NE(error_of(huge).find("x.json: not valid JSON"), std::string::npos) << error_of(huge);
    auto span = parse_can_device(
        head + R"("axes": [{"channel": "s", "signal": "SteeringAngle", "range": [-1e308, 1e308]}]})", dir + "x.json");
    EXPECT_EQ(error_of(span), dir + "x.json: axes[0].range: [-1e+308, 1e+308] spans more than a double holds");
    auto stale = parse_can_device(
        head + R"("stale_after_ms": 1e300, "axes": [{"channel": "s", "signal": "SteeringAngle"}]})", dir + "x.json");
    EXPECT_NE(
        error_of(stale).find("stale_after_ms: 1e+300: expected a positive number of milliseconds, at most 86400000"),
        std::string::npos)
        << error_of(stale);
    // Mode is 2 bits: raw values 0 to 3.
    auto wide_value =
        parse_can_device(head + R"("buttons": [{"channel": "b", "signal": "Mode", "value": 300}]})", dir + "x.json");
    EXPECT_EQ(error_of(wide_value),
              dir + "x.json: buttons[0].value: 300 is not a raw value of signal Mode (2 bits: 0 to 3)");
    auto half =
        parse_can_device(head + R"("buttons": [{"channel": "b", "signal": "Mode", "value": 1.5}]})", dir + "x.json");
    EXPECT_NE(error_of(half).find("1.5 is not a raw value (a whole number) of signal Mode"), std::string::npos)
        << error_of(half);
    auto iface =
        parse_can_device(R"({"name": "w", "interface": "can/0", "dbc": "wheel.dbc", "axes": []})", dir + "x.json");
    EXPECT_EQ(
        error_of(iface),
        dir + "x.json: interface: \"can/0\" is not an interface name (1 to 15 characters, no '/', ':' or spaces)");
}

// The DBC's own numbers as the description uses them: a start value the signal's bits cannot
// hold (cast from 1e300 to an integer before), a name under two multiplexer values.
TEST(CanDevice, DbcValuesTheMappingUsesAreChecked) {
    auto start = describe("start", R"({"name": "w", "interface": "vcan0", "dbc": "d.dbc",
        "outputs": [{"name": "level", "message": "Out", "signal": "Level"}]})",
                          kWideDbc);
    EXPECT_NE(
        error_of(start).find("outputs[0]: message Out: signal Spare's GenSigStartValue 1e+300 is not a raw value of "
                             "its 8 bits (0 to 255)"),
        std::string::npos)
        << error_of(start);
    auto mux = describe("mux", R"({"name": "w", "interface": "vcan0", "dbc": "d.dbc",
        "axes": [{"channel": "t", "message": "Muxed", "signal": "T", "range": [0, 255]}]})",
                        kWideDbc);
    EXPECT_NE(error_of(mux).find("axes[0].signal: message Muxed has signal T under more than one multiplexer value"),
              std::string::npos)
        << error_of(mux);
}

// A button's raw value is compared exactly: 2^64 - 1 and 2^64 - 2 are one double (2^64),
// but only the first is the raw value of an all-ones frame.
TEST(CanDevice, ButtonValuesMatchTheExactRawValue) {
    Bench b(describe("exact", R"({"name": "w", "interface": "vcan0", "dbc": "d.dbc",
        "buttons": [{"channel": "all ones", "signal": "U64", "value": 18446744073709551615},
                    {"channel": "one less", "signal": "U64", "value": 18446744073709551614}]})",
                     kWideDbc));
    ASSERT_TRUE(b.device);
    ASSERT_TRUE(b.peer->write(frame(100, std::vector<std::uint8_t>(8, 0xFF))));
    b.pump();
    EXPECT_EQ(b.last("all ones"), 1.0);
    EXPECT_EQ(b.last("one less"), 0.0);
}

// A float signal's raw value is its float (cantools reads GenSigStartValue as raw_initial and
// packs it with struct.pack('f')): start values 1.5 and 1.0 go out as IEEE 754 singles,
// 1.5 = 0 01111111 100...0 = 0x3FC00000 and 1.0 = 0x3F800000, little-endian. They were read
// as bit patterns: 1.5 refused the description, 1.0 went out as 0x00000001.
const char* kFloatDbc =
    "BO_ 200 Floats: 8 X\n SG_ F : 0|32@1+ (1,0) [0|0] \"\" X\n SG_ G : 32|32@1+ (1,0) [0|0] \"\" X\n"
    "BA_DEF_ SG_ \"GenSigStartValue\" FLOAT 0 0;\nBA_ \"GenSigStartValue\" SG_ 200 F 1.5;\n"
    "BA_ \"GenSigStartValue\" SG_ 200 G 1.0;\nVAL_ 200 G 1 \"One\" ;\n"
    "SIG_VALTYPE_ 200 F : 1;\nSIG_VALTYPE_ 200 G : 1;\n";

TEST(CanDevice, FloatStartValuesAreTheirFloats) {
    Bench b(describe("float_start", R"({"name": "w", "interface": "vcan0", "dbc": "d.dbc",
        "outputs": [{"name": "f", "message": "Floats", "signal": "F"}]})",
                     kFloatDbc));
    ASSERT_TRUE(b.device);
    b.pump();  // no cycle time: sent once with its start values
    auto f = b.peer->read(0);
    ASSERT_TRUE(f && *f);
    const std::vector<std::uint8_t> got((*f)->data.begin(), (*f)->data.begin() + (*f)->len);
    EXPECT_EQ(got, (std::vector<std::uint8_t>{0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x80, 0x3F}));
    // A start value past a 32-bit float is an error naming it.
    auto huge = describe("float_huge", R"({"name": "w", "interface": "vcan0", "dbc": "d.dbc",
        "outputs": [{"name": "f", "message": "Floats", "signal": "F"}]})",
                         std::string(kFloatDbc) + "BA_ \"GenSigStartValue\" SG_ 200 G 1e300;\n");
    EXPECT_NE(error_of(huge).find("outputs[0]: message Floats: signal G: raw value 1e+300, beyond a 32-bit float"),
              std::string::npos)
        << error_of(huge);
}

// A button's value on a float signal is a float: pressed when the frame decodes to the float
// the value becomes (0.1 as a single is 0x3DCCCCCD: 0 01111011 10011001100110011001101, the
// mantissa rounded up), and a label names the integer its float equals. 0.1 used to be
// refused as "not a whole number", and 1 compared with the bits 0x3F800000.
TEST(CanDevice, FloatButtonValuesCompareDecodedValues) {
    Bench b(describe("float_button", R"({"name": "w", "interface": "vcan0", "dbc": "d.dbc",
        "buttons": [{"channel": "tenth", "signal": "F", "value": 0.1},
                    {"channel": "one", "signal": "G", "value": 1},
                    {"channel": "label", "signal": "G", "value": "One"}]})",
                     kFloatDbc));
    ASSERT_TRUE(b.device);
    ASSERT_TRUE(b.peer->write(frame(200, {0xCD, 0xCC, 0xCC, 0x3D, 0x00, 0x00, 0x80, 0x3F})));
    b.pump();
    EXPECT_EQ(b.last("tenth"), 1.0);
    EXPECT_EQ(b.last("one"), 1.0);
    EXPECT_EQ(b.last("label"), 1.0);
    ASSERT_TRUE(b.peer->write(frame(200, {0xCE, 0xCC, 0xCC, 0x3D, 0x00, 0x00, 0x00, 0x40})));  // next float, 2.0
    b.pump();
    EXPECT_EQ(b.last("tenth"), 0.0);
    EXPECT_EQ(b.last("one"), 0.0);
    EXPECT_EQ(b.last("label"), 0.0);
}

// Values given to an output go through the encoder's checks: a 64-bit unsigned signal takes
// 2^64 - 2048 (the largest double below 2^64) and refuses 2^64 (what 2^64 - 1 is as a
// double), negative values, NaN and infinities, each an error naming the output.
TEST(CanDevice, OutputValuesTheSignalCannotCarryAreErrors) {
    Bench b(describe("outputs", R"({"name": "w", "interface": "vcan0", "dbc": "d.dbc",
        "outputs": [{"name": "big", "message": "Big", "signal": "U64"}]})",
                     kWideDbc));
    ASSERT_TRUE(b.device);
    EXPECT_TRUE(b.device->set_output("big", 18446744073709549568.0));
    for (double v : {18446744073709551615.0, -1.0, static_cast<double>(NAN), static_cast<double>(INFINITY), 1e300}) {
        auto s = b.device->set_output("big", v);
        ASSERT_FALSE(s) << v;
        EXPECT_NE(s.error().message.find("output big: signal U64"), std::string::npos) << s.error().message;
    }
    b.pump();  // the accepted value went out: all bits but the low 11
    CanFrame got;
    bool found = false;
    while (auto f = b.peer->read(0)) {
        if (!*f) break;
        if ((*f)->id == 100) {
            got = **f;
            found = true;
        }
    }
    ASSERT_TRUE(found);
    EXPECT_EQ(got.data[0], 0x00);
    EXPECT_EQ(got.data[1], 0xF8);
    for (int i = 2; i < 8; ++i) EXPECT_EQ(got.data[static_cast<std::size_t>(i)], 0xFF) << i;
}
