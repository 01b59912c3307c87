// The wired Xbox 360 driver on a simulated USB transport: reports built byte by byte from
// drivers/input/joystick/xpad.c's layout decode to the right sticks, triggers, d-pad and
// buttons; rumble and LED commands go out as xpad.c builds them. (The lane runs the same
// driver through libusb against a FunctionFS gadget.)
#include <gtest/gtest.h>

#include <map>

#include "devices/usb/xbox360_driver.h"
#include "sims/devices/simulated_usb.h"
#include "sims/devices/xbox360_peer.h"

namespace vergence::devices::usb {
namespace {

TEST(Xbox360, ReportBytesAsXpadReadsThem) {
    // xpad360_process_packet: byte 2 d-pad and start/back/sticks, byte 3 shoulders, guide
    // and A B X Y, 4-5 triggers, 6-13 the sticks as signed little-endian 16 bits.
    const auto r = sims::xbox360_report(-32768, 32767, 256, -2, 10, 200, 0x21, 0x84);
    ASSERT_EQ(r.size(), 20u);
    EXPECT_EQ(r[0], 0x00);
    EXPECT_EQ(r[1], 0x14);
    EXPECT_EQ(r[6], 0x00);  // -32768 = 0x8000
    EXPECT_EQ(r[7], 0x80);
    EXPECT_EQ(r[8], 0xff);  // 32767 = 0x7fff
    EXPECT_EQ(r[9], 0x7f);
    EXPECT_EQ(r[10], 0x00);  // 256
    EXPECT_EQ(r[11], 0x01);
    EXPECT_EQ(r[12], 0xfe);  // -2 = 0xfffe
    EXPECT_EQ(r[13], 0xff);
    const auto in = parse_xbox360_report(r).value();
    EXPECT_EQ(in.lx, -32768);
    EXPECT_EQ(in.ly, 32767);
    EXPECT_EQ(in.rx, 256);
    EXPECT_EQ(in.ry, -2);
    EXPECT_EQ(in.lt, 10);
    EXPECT_EQ(in.rt, 200);
    EXPECT_FALSE(parse_xbox360_report(std::vector<std::uint8_t>{0x01, 0x03, 0x06}));  // an LED status message
    EXPECT_EQ(xbox360_rumble(0x80, 0x40), (std::vector<std::uint8_t>{0x00, 0x08, 0x00, 0x80, 0x40, 0, 0, 0}));
    EXPECT_EQ(xbox360_led(6), (std::vector<std::uint8_t>{0x01, 0x03, 0x06}));
}

TEST(Xbox360, DriverDecodesAndSendsOutputs) {
    VirtualClock clock(0);
    UsbDeviceInfo info;
    info.path = "sim:xbox";
    info.vendor = kMicrosoftVendor;
    info.product = kXbox360Controller;
    info.endpoints = {{0x81, 3, 32, 4}, {0x02, 3, 32, 8}};
    // d-pad up and left (0x01 | 0x04), back (0x20); B (0x20) and RB (0x02).
    std::vector<sims::UsbReport> reports = {
        {kNanosPerMilli, sims::xbox360_report(16384, -16384, -32767, 32767, 0, 255, 0x25, 0x22)},
        {2 * kNanosPerMilli, sims::xbox360_report(0, 0, 0, 0, 51, 0, 0x08, 0x04)}};
    auto t = std::make_unique<sims::SimulatedUsbTransport>(info, reports, clock, 0);
    sims::SimulatedUsbTransport* sim = t.get();
    Transport tr;
    tr.usb = std::move(t);
    DeviceDescriptor d;
    d.path = "sim:xbox";
    auto dev = Xbox360Driver().open(d, std::move(tr));
    ASSERT_TRUE(dev) << dev.error().message;
    // The pad SDL's vocabulary was named after: every control present, LB the left shoulder.
    const GamepadLayout& g = (*dev)->gamepad();
    for (std::size_t i = 0; i < kGamepadButtons; ++i)
        EXPECT_GE(g.button(static_cast<GamepadButton>(i)).channel, 0) << gamepad_name(static_cast<GamepadButton>(i));
    for (std::size_t i = 0; i < kGamepadAxes; ++i)
        EXPECT_GE(g.axis(static_cast<GamepadAxis>(i)).channel, 0) << gamepad_name(static_cast<GamepadAxis>(i));
    const auto channel = [&](GamepadLayout::Source src) {
        return src.channel < 0 ? std::string("-") : (*dev)->channels()[static_cast<std::size_t>(src.channel)].name;
    };
    EXPECT_EQ(channel(g.button(GamepadButton::leftshoulder)), "lb");
    EXPECT_EQ(channel(g.button(GamepadButton::a)), "a");
    EXPECT_EQ(channel(g.button(GamepadButton::b)), "b");
    EXPECT_EQ(channel(g.axis(GamepadAxis::lefttrigger)), "lt");
    // xpad's d-pad up is ABS_HAT0Y -1: dpup is the hat's negative half.
    EXPECT_EQ(channel(g.button(GamepadButton::dpup)), "hat y");
    EXPECT_EQ(g.button(GamepadButton::dpup).sign, -1);
    std::vector<std::map<std::string, double>> states(1);
    clock.set(kNanosPerMilli);
    auto read_all = [&] {
        while ((*dev)->read_input(0).value()) {
            Sample s;
            while ((*dev)->ring().pop(s))
                if (s.kind != ChannelKind::raw) states.back()[(*dev)->channels()[s.channel].name] = s.value;
        }
    };
    read_all();
    const auto& a = states.back();
    EXPECT_NEAR(a.at("left x"), 16384.0 / 32767, 1e-12);
    EXPECT_NEAR(a.at("left y"), 16384.0 / 32767, 1e-12);  // sent -16384 (down): +
    EXPECT_DOUBLE_EQ(a.at("right x"), -1.0);
    EXPECT_DOUBLE_EQ(a.at("right y"), -1.0);  // sent 32767 (up): -1
    EXPECT_DOUBLE_EQ(a.at("rt"), 1.0);
    EXPECT_DOUBLE_EQ(a.at("hat x"), -1.0);  // left
    EXPECT_DOUBLE_EQ(a.at("hat y"), -1.0);  // up: north is -1
    EXPECT_EQ(a.at("back"), 1);
    EXPECT_EQ(a.at("b"), 1);
    EXPECT_EQ(a.at("rb"), 1);
    EXPECT_EQ(a.at("a"), 0);
    clock.set(2 * kNanosPerMilli);
    states.emplace_back(states.back());
    read_all();
    const auto& b = states.back();
    EXPECT_DOUBLE_EQ(b.at("hat x"), 1.0);  // right
    EXPECT_DOUBLE_EQ(b.at("hat y"), 0.0);
    EXPECT_EQ(b.at("guide"), 1);
    EXPECT_NEAR(b.at("lt"), 0.2, 1e-12);
    EXPECT_EQ(b.at("back"), 0);
    // Outputs: the LED the driver lit on open, then what the runtime asks for, on EP 0x02.
    ASSERT_TRUE((*dev)->set_output("rumble weak", 1.0));
    ASSERT_TRUE((*dev)->set_output("led", 10));
    EXPECT_FALSE((*dev)->set_output("horn", 1.0));
    const auto sent = sim->sent();
    ASSERT_EQ(sent.size(), 3u);
    for (const auto& x : sent) EXPECT_EQ(x.endpoint, 0x02);
    EXPECT_EQ(sent[0].data, xbox360_led(2));
    EXPECT_EQ(sent[1].data, xbox360_rumble(0, 255));
    EXPECT_EQ(sent[2].data, xbox360_led(10));
}

TEST(Xbox360, TheProbeTableTakesTheInterfaceClass) {
    DeviceDescriptor d;
    d.transport = TransportKind::usb;
    d.vendor = 0x0e6f;  // a third-party pad speaking the same protocol
    d.product = 0x0213;
    d.interface_class = 0xFF;
    d.interface_subclass = 0x5D;
    d.interface_protocol = 0x01;
    bool any = false;
    for (const ProbeKey& k : Xbox360Driver().probes()) any |= k.matches(d);
    EXPECT_TRUE(any);
    d.interface_protocol = 0x81;  // the wireless receiver's protocol: not this driver
    any = false;
    for (const ProbeKey& k : Xbox360Driver().probes()) any |= k.matches(d);
    EXPECT_FALSE(any);
}

}  // namespace
}  // namespace vergence::devices::usb
