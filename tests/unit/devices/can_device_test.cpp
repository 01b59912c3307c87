// The CAN driver on the simulated bus (no kernel): the example wheel's description
// (examples/can/wheel.json) mapping frames whose bytes are worked out by hand, the stale and
// recover rule, output cycle times, filters and error frames.
#include <gtest/gtest.h>

#include "base/clock.h"
#include "devices/can/can_device.h"
#include "devices/can/socketcan.h"
#include "sims/simulated_can_bus.h"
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

    Bench() {
        auto config = load_can_device(test::source_dir() + "/examples/can/wheel.json");
        EXPECT_TRUE(config) << config.error().message;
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
    EXPECT_EQ(names, (std::vector<std::string>{"steering", "throttle", "brake", "button 1", "button 3", "track mode", "frame"}));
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
        "axes": [{"channel": "s", "signal": "NoSuchSignal", "range": [0, 1]}]})", dir + "x.json");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().message, dir + "x.json: axes[0].signal: the DBC has no signal NoSuchSignal");
    auto dup = parse_can_device(R"({"name": "w", "interface": "vcan0", "dbc": "wheel.dbc",
        "buttons": [{"channel": "b", "signal": "PaddleLeft", "threshold": 1},
                    {"channel": "b", "signal": "PaddleRight", "threshold": 1}]})", dir + "x.json");
    ASSERT_FALSE(dup);
    EXPECT_NE(dup.error().message.find("buttons[1].channel: \"b\" is used twice"), std::string::npos);
    auto label = parse_can_device(R"({"name": "w", "interface": "vcan0", "dbc": "wheel.dbc",
        "buttons": [{"channel": "b", "signal": "Mode", "value": "Drift"}]})", dir + "x.json");
    ASSERT_FALSE(label);
    EXPECT_NE(label.error().message.find("has no value labelled Drift"), std::string::npos);
    auto nodbc = parse_can_device(R"({"name": "w", "interface": "vcan0", "dbc": "missing.dbc", "axes": []})", dir + "x.json");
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
    const bool no_can = m == "this kernel has no CAN sockets (Address family not supported by protocol): load them with "
                             "`modprobe can-raw`; for testing without hardware also `modprobe vcan`";
    const bool no_iface = m.rfind("no CAN interface vgnone0 (`ip link show` lists them", 0) == 0;
    EXPECT_TRUE(no_can || no_iface) << m;
}
