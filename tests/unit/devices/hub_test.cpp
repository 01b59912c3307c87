// The hub with simulated devices: probe-table binding, proxies across unplug and replug,
// stale handles, reader threads, failures and ring overflow.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "devices/hid/generic_driver.h"
#include "devices/hub.h"
#include "devices/pose_driver.h"
#include "sims/devices/simulated_controller.h"
#include "sims/devices/simulated_source.h"
#include "sims/devices/tracker_stream.h"

namespace vergence::devices {
namespace {

DeviceDescriptor tracker_descriptor(const std::string& path = "sim:tracker") {
    DeviceDescriptor d;
    d.path = path;
    d.role = "head";
    d.transport = TransportKind::pose;
    return d;
}

sims::SimulatedSource::Opener tracker_opener(Clock& clock, double rate = 1000) {
    return [&clock, rate]() -> Result<Transport> {
        Transport t;
        t.pose =
            std::make_unique<sims::TrackerStream>("head", sims::SimulatedTracker::still({0, 0, 0.65}), rate, clock, 0);
        return t;
    };
}

DeviceDescriptor controller_descriptor() {
    DeviceDescriptor d;
    d.path = "sim:controller";
    d.role = "controller";
    d.transport = TransportKind::hid;
    d.vendor = 0x1209;
    d.product = 0x0001;
    d.usage_page = 0x01;
    d.usage = 0x05;
    return d;
}

sims::SimulatedSource::Opener controller_opener(Clock& clock, std::vector<sims::HidStep> script) {
    return [&clock, script]() -> Result<Transport> {
        auto t = sims::SimulatedHidTransport::create(sims::controller_config(script), clock, 0);
        if (!t) return t.error();
        Transport tr;
        tr.hid = std::move(*t);
        return tr;
    };
}

struct Rig {
    VirtualClock clock{0};
    DeviceHub hub{clock, DeviceHub::Mode::pumped};
    sims::SimulatedSource* sims = nullptr;
    Rig() {
        hub.add_driver(std::make_unique<PoseStreamDriver>());
        hub.add_driver(std::make_unique<hid::GenericDriver>());
        auto s = std::make_unique<sims::SimulatedSource>();
        sims = s.get();
        hub.add_source(std::move(s));
    }
    void advance_to(Time t) {
        clock.set(t);
        hub.update(t);
    }
};

TEST(Hub, BindsByProbeTableAndFillsProxies) {
    Rig r;
    auto script = sims::parse_controller_script("0.01 axis x 0.5\n0.02 press 2\n");
    ASSERT_TRUE(script);
    r.sims->add(tracker_descriptor(), tracker_opener(r.clock));
    r.sims->add(controller_descriptor(), controller_opener(r.clock, *script));
    DeviceProxy& head = r.hub.proxy({"", "", "head"});
    DeviceProxy& pad = r.hub.proxy({"", "", "controller"});
    r.advance_to(0);  // plugged in at 0
    r.advance_to(30 * kNanosPerMilli);
    const auto list = r.hub.devices();
    ASSERT_EQ(list.size(), 2u);
    EXPECT_EQ(list[0].driver, "pose-stream");
    EXPECT_EQ(list[1].driver, "hid-generic");
    ASSERT_TRUE(head.connected());
    ASSERT_NE(head.poses(), nullptr);
    EXPECT_EQ(head.poses()->size(), 31u);  // 1 kHz from t = 0 to 30 ms
    EXPECT_TRUE(pad.connected());
    EXPECT_NEAR(*pad.axis("x"), 16384.0 * 2 / 65534, 1e-9);  // 0.5 -> 16384 of -32767..32767
    EXPECT_TRUE(pad.button("button 2"));
    EXPECT_FALSE(pad.button("button 1"));
    // An axis is not a button, whatever its value: a pad's axis "x" at 0.5 does not press an
    // Xbox-style button "x".
    EXPECT_FALSE(pad.button("x"));
}

// The standard gamepad vocabulary through the generic driver's layout: button 1 is a, button
// 4 is b (bottom and right face buttons), X and Rz the left and right sticks' x, the hat's
// west half dpleft; a control the pad lacks reads as released and 0.
TEST(Hub, AGenericPadAnswersInTheGamepadVocabulary) {
    Rig r;
    auto script = sims::parse_controller_script("0.01 axis x 0.5\n0.01 axis rz -1\n0.02 press 4\n0.02 hat w\n");
    ASSERT_TRUE(script);
    r.sims->add(controller_descriptor(), controller_opener(r.clock, *script));
    DeviceProxy& pad = r.hub.proxy({"", "", "controller"});
    r.advance_to(0);
    r.advance_to(30 * kNanosPerMilli);
    ASSERT_TRUE(pad.connected());
    EXPECT_TRUE(pad.pressed(GamepadButton::b));
    EXPECT_FALSE(pad.pressed(GamepadButton::a));
    EXPECT_TRUE(pad.pressed(GamepadButton::dpleft));
    EXPECT_FALSE(pad.pressed(GamepadButton::dpright));
    EXPECT_FALSE(pad.pressed(GamepadButton::dpup));
    EXPECT_NEAR(pad.value(GamepadAxis::leftx), 16384.0 * 2 / 65534, 1e-9);
    EXPECT_DOUBLE_EQ(pad.value(GamepadAxis::rightx), -1.0);
    EXPECT_FALSE(pad.pressed(GamepadButton::guide));  // button 13 is not in the table
    ASSERT_TRUE(pad.last(GamepadButton::b));
    EXPECT_EQ(pad.last(GamepadButton::b)->arrival, 20 * kNanosPerMilli);
    // A tracker is no gamepad: every control reads as released.
    EXPECT_TRUE(r.hub.proxy({"", "", "head"}).gamepad().empty());
}

TEST(Gamepad, NamesAreSdlsAndRoundTrip) {
    const char* buttons[] = {"a",
                             "b",
                             "x",
                             "y",
                             "back",
                             "guide",
                             "start",
                             "leftstick",
                             "rightstick",
                             "leftshoulder",
                             "rightshoulder",
                             "dpup",
                             "dpdown",
                             "dpleft",
                             "dpright"};
    const char* axes[] = {"leftx", "lefty", "rightx", "righty", "lefttrigger", "righttrigger"};
    for (const char* n : buttons) {
        const auto b = gamepad_button(n);
        ASSERT_TRUE(b) << n;
        EXPECT_EQ(gamepad_name(*b), n);
    }
    for (const char* n : axes) {
        const auto a = gamepad_axis(n);
        ASSERT_TRUE(a) << n;
        EXPECT_EQ(gamepad_name(*a), n);
    }
    EXPECT_FALSE(gamepad_button("cross"));
    EXPECT_FALSE(gamepad_axis("x"));
}

TEST(Gamepad, AHalfAxisPressesPastHalfWayAndATableSkipsMissingChannels) {
    const std::vector<ChannelInfo> channels = {{ChannelKind::axis, "hat x", "", -1, 1},
                                               {ChannelKind::button, "cross", "", 0, 1}};
    const GamepadBinding table[] = {{"dpleft", "hat x", -1}, {"dpright", "hat x", 1}, {"a", "cross"}, {"b", "circle"}};
    const GamepadLayout g(table, channels);
    EXPECT_EQ(g.button(GamepadButton::dpleft).channel, 0);
    EXPECT_EQ(g.button(GamepadButton::a).channel, 1);
    EXPECT_EQ(g.button(GamepadButton::b).channel, -1);  // no "circle" channel
    EXPECT_TRUE(GamepadLayout::pressed(g.button(GamepadButton::dpleft), -1.0));
    EXPECT_FALSE(GamepadLayout::pressed(g.button(GamepadButton::dpright), -1.0));
    EXPECT_FALSE(GamepadLayout::pressed(g.button(GamepadButton::dpleft), -0.5));
    EXPECT_DOUBLE_EQ(GamepadLayout::value(g.button(GamepadButton::dpright), 0.75), 0.75);
    EXPECT_DOUBLE_EQ(GamepadLayout::value(g.button(GamepadButton::dpright), -0.75), 0.0);
    EXPECT_FALSE(g.empty());
    EXPECT_TRUE(GamepadLayout({}, channels).empty());
}

// A described device (a CAN description names its channels): a channel named after a control
// is that control, before the numbered names; a numbered channel still counts.
TEST(Gamepad, ADescribedDeviceTakesControlNamesThenNumberedOnes) {
    const std::vector<ChannelInfo> channels = {{ChannelKind::button, "button 1", "", 0, 1},
                                               {ChannelKind::button, "a", "", 0, 1},
                                               {ChannelKind::button, "button 3", "", 0, 1},
                                               {ChannelKind::axis, "steering", "", -1, 1}};
    const GamepadLayout g(described_gamepad_table(), channels);
    EXPECT_EQ(g.button(GamepadButton::a).channel, 1);
    EXPECT_EQ(g.button(GamepadButton::y).channel, 2);  // button 3 is y
    EXPECT_EQ(g.button(GamepadButton::x).channel, -1);
    EXPECT_EQ(g.axis(GamepadAxis::leftx).channel, -1);  // a wheel's steering is no stick
}

// A button is never read from a whole axis: a described device whose stick axes are named "x"
// and "y" (as a generic pad's are) has them as leftx and lefty, not as the x and y buttons.
TEST(Gamepad, AStickNamedXIsNoXButton) {
    const std::vector<ChannelInfo> channels = {{ChannelKind::axis, "x", "", -1, 1},
                                               {ChannelKind::axis, "y", "", -1, 1},
                                               {ChannelKind::button, "button 2", "", 0, 1}};
    const GamepadLayout g(described_gamepad_table(), channels);
    EXPECT_EQ(g.axis(GamepadAxis::leftx).channel, 0);
    EXPECT_EQ(g.axis(GamepadAxis::lefty).channel, 1);
    EXPECT_EQ(g.button(GamepadButton::x).channel, 2);  // from "button 2", not the axis "x"
    EXPECT_EQ(g.button(GamepadButton::y).channel, -1);
    // And a half-axis binding needs an axis: a button channel named "hat x" is no dpad.
    const std::vector<ChannelInfo> odd = {{ChannelKind::button, "hat x", "", 0, 1}};
    EXPECT_EQ(GamepadLayout(numbered_gamepad_table(), odd).button(GamepadButton::dpleft).channel, -1);
}

// A driver that makes devices which only say who made them, and one that bursts samples.
struct TagDriver final : Driver {
    std::string tag;
    ProbeKey key;
    int burst = 0;  // samples emitted by each read
    TagDriver(std::string t, ProbeKey k, int b = 0) : tag(std::move(t)), key(k), burst(b) {}
    std::string_view name() const override { return tag; }
    std::vector<ProbeKey> probes() const override { return {key}; }
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport) override {
        struct Tagged final : Device {
            int burst, done = 0;
            Tagged(const DeviceDescriptor& dd, const std::string& t, int b)
                : Device(dd, t, {ChannelInfo{ChannelKind::axis, "a", "", -1, 1}}), burst(b) {}
            Result<bool> read_input(Duration) override {
                if (done++) return false;
                for (int i = 0; i < burst; ++i) emit(Sample{});
                return burst > 0;
            }
        };
        return std::unique_ptr<Device>(std::make_unique<Tagged>(d, tag, burst));
    }
};

TEST(Hub, MostSpecificDriverWins) {
    Rig r;
    ProbeKey any;
    any.transport = TransportKind::hid;
    ProbeKey exact = any;
    exact.vendor = 0x1209;
    exact.product = 0x0001;
    r.hub.add_driver(std::make_unique<TagDriver>("any-hid", any));
    r.hub.add_driver(std::make_unique<TagDriver>("exact", exact));
    DeviceDescriptor other = controller_descriptor();
    other.path = "sim:other";
    other.product = 2;
    r.sims->add(controller_descriptor(), controller_opener(r.clock, {}));
    r.sims->add(other, controller_opener(r.clock, {}));
    r.advance_to(0);
    const auto list = r.hub.devices();
    ASSERT_EQ(list.size(), 2u);
    // The gamepad usage row of hid-generic (usage page + usage: 3) loses to vendor + product
    // (12); the other device has no vendor match, and hid-generic beats "any HID" (0).
    EXPECT_EQ(list[0].driver, "exact");
    EXPECT_EQ(list[1].driver, "hid-generic");
}

TEST(Hub, RingOverflowIsCountedPerDevice) {
    Rig r;
    ProbeKey any;
    any.transport = TransportKind::usb;
    r.hub.add_driver(std::make_unique<TagDriver>("burst", any, 3000));
    DeviceDescriptor d;
    d.path = "sim:burst";
    d.transport = TransportKind::usb;
    r.sims->add(d, []() -> Result<Transport> { return Transport{}; });
    r.advance_to(0);
    const auto list = r.hub.devices();
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].samples, 1024u);  // the ring's capacity
    EXPECT_EQ(list[0].overflows, 3000u - 1024u);
    EXPECT_EQ(r.hub.overflows(), 3000u - 1024u);
}

TEST(Hub, UnplugKeepsLastValueAndStaleHandleReplugRebinds) {
    Rig r;
    auto script = sims::parse_controller_script("0.01 axis y -1\n");
    ASSERT_TRUE(script);
    r.sims->add(controller_descriptor(), controller_opener(r.clock, *script));
    DeviceProxy& pad = r.hub.proxy({"sim:controller", "", ""});
    r.advance_to(20 * kNanosPerMilli);
    ASSERT_TRUE(pad.connected());
    const DeviceHandle first = pad.handle();
    EXPECT_FALSE(r.hub.is_stale(first));
    EXPECT_DOUBLE_EQ(*pad.axis("y"), -1.0);

    r.sims->unplug("sim:controller");
    r.advance_to(30 * kNanosPerMilli);
    EXPECT_FALSE(pad.connected());
    EXPECT_DOUBLE_EQ(*pad.axis("y"), -1.0);  // the last value stays
    EXPECT_TRUE(r.hub.is_stale(first));
    EXPECT_EQ(r.hub.channel_state(first), nullptr);
    EXPECT_TRUE(r.hub.devices().empty());

    r.sims->plug("sim:controller");
    r.advance_to(40 * kNanosPerMilli);
    EXPECT_TRUE(pad.connected());
    EXPECT_EQ(pad.binds(), 2u);
    EXPECT_NE(pad.handle(), first);  // same slot, new generation
    EXPECT_EQ(pad.handle().index, first.index);
    EXPECT_TRUE(r.hub.is_stale(first));
}

TEST(Hub, HundredHotplugCyclesWhileReaderThreadsRead) {
    SteadyClock clock;
    DeviceHub hub(clock, DeviceHub::Mode::threaded);
    hub.add_driver(std::make_unique<PoseStreamDriver>());
    auto s = std::make_unique<sims::SimulatedSource>();
    sims::SimulatedSource* sims = s.get();
    hub.add_source(std::move(s));
    sims->add(tracker_descriptor(), tracker_opener(clock, 2000));
    DeviceProxy& head = hub.proxy({"", "", "head"});
    Time newest = -1;  // of the proxy's history: each plug's reader thread must add to it
    for (int cycle = 0; cycle < 100; ++cycle) {
        hub.update(clock.now());
        ASSERT_TRUE(head.connected()) << cycle;
        // The reader thread reads meanwhile; on a loaded machine it may take a while to run
        // at all, so wait (up to 5 s) for this plug's first pose rather than a fixed time.
        const Time limit = clock.now() + 5 * kNanosPerSecond;
        while ((!head.poses() || head.poses()->size() == 0 || head.poses()->newest() <= newest) &&
               clock.now() < limit) {
            clock.sleep_until(clock.now() + kNanosPerMilli);
            hub.update(clock.now());
        }
        ASSERT_TRUE(head.poses() && head.poses()->size() > 0 && head.poses()->newest() > newest)
            << "no pose from the reader thread in plug " << cycle;
        newest = head.poses()->newest();
        sims->unplug("sim:tracker");
        hub.update(clock.now());
        ASSERT_FALSE(head.connected()) << cycle;
        ASSERT_NE(head.poses(), nullptr);  // the proxy's history outlives the device
        sims->plug("sim:tracker");
    }
    hub.update(clock.now());
    EXPECT_EQ(head.binds(), 101u);
    EXPECT_GT(head.poses()->size(), 100u);
}

TEST(Hub, ADeviceThatFailsIsUnboundWithAMessage) {
    struct Failing final : PoseStream {
        std::string n = "failing";
        int reads = 0;
        const std::string& name() const override { return n; }
        Result<std::optional<PoseReading>> read(Duration) override {
            if (++reads > 3) return Error{"device vanished mid-read"};
            return std::optional<PoseReading>(PoseReading{0, PoseSample{}});
        }
    };
    Rig r;
    r.sims->add(tracker_descriptor("sim:failing"), []() -> Result<Transport> {
        Transport t;
        t.pose = std::make_unique<Failing>();
        return t;
    });
    DeviceProxy& p = r.hub.proxy({"sim:failing", "", ""});
    r.advance_to(0);
    EXPECT_FALSE(p.connected());
    const auto messages = r.hub.take_messages();
    ASSERT_EQ(messages.size(), 1u);
    EXPECT_NE(messages[0].find("vanished mid-read"), std::string::npos);
    EXPECT_TRUE(r.hub.devices().empty());
}

TEST(Hub, NoDriverIsAMessageNotACrash) {
    Rig r;
    DeviceDescriptor d = controller_descriptor();
    d.usage = 0x02;  // a mouse: no driver for it
    r.sims->add(d, controller_opener(r.clock, {}));
    r.advance_to(0);
    EXPECT_TRUE(r.hub.devices().empty());
    const auto m = r.hub.take_messages();
    ASSERT_EQ(m.size(), 1u);
    EXPECT_NE(m[0].find("no driver"), std::string::npos);
}

}  // namespace
}  // namespace vergence::devices
