// Simulated devices: the controller's script, the HID device's reports decoded back by the
// generic driver, the CAN bus's vcan semantics, the USB device's transfers.
#include <gtest/gtest.h>

#include <cmath>

#include "devices/hid/generic_driver.h"
#include "devices/hid/report_fields.h"
#include "devices/hid/usages.h"
#include "sims/devices/simulated_can_bus.h"
#include "sims/devices/simulated_controller.h"
#include "sims/devices/simulated_usb.h"

namespace vergence::sims {
namespace {

using namespace devices;

TEST(ControllerScript, ParsesAndReportsErrorsByLine) {
    auto s =
        parse_controller_script("# comment\n0.5 axis x -1\n1 press 3 # inline\n1.25 hat ne\n2 release 3\n", "pad.txt");
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->size(), 4u);
    EXPECT_EQ((*s)[0].t, 500'000'000);
    EXPECT_EQ((*s)[0].usage, hid::kX);
    EXPECT_EQ((*s)[0].value, -32767);
    EXPECT_EQ((*s)[1].usage, hid::usage(hid::kPageButton, 3));
    EXPECT_EQ((*s)[2].value, 1);  // ne: position 1 of 0..7 from north, clockwise
    auto err = [](const char* text) {
        auto r = parse_controller_script(text, "pad.txt");
        return r ? std::string("(parsed)") : r.error().message;
    };
    EXPECT_NE(err("0 axis w 0\n").find("pad.txt:1: unknown axis 'w'"), std::string::npos);
    EXPECT_NE(err("0 axis x 2\n").find("in -1..1"), std::string::npos);
    EXPECT_NE(err("0 press 17\n").find("button number 1..16"), std::string::npos);
    EXPECT_NE(err("1 press 1\n0.5 release 1\n").find("pad.txt:2: time goes backwards"), std::string::npos);
    EXPECT_NE(err("x press 1\n").find("expected a time"), std::string::npos);
    EXPECT_NE(err("0 jump\n").find("pad.txt:1: unknown command 'jump'"), std::string::npos);
    EXPECT_NE(err("0 hat up\n").find("hat direction"), std::string::npos);
    // Found by fuzz_script: a time past the nanosecond clock's range came back negative.
    EXPECT_NE(err("1e300 press 1\n").find("pad.txt:1: expected a time in seconds (0 to 9e9)"), std::string::npos);
}

// Each malformed line shape gets its own message at file:line, naming what is wrong and, for a
// word too many, the word (issue 13: "0 press 1 2" was reported as a bad button number).
TEST(ControllerScript, EveryMalformedShapeSaysWhatIsWrong) {
    auto err = [](const std::string& text) {
        auto r = parse_controller_script(text, "pad.txt");
        return r ? std::string("(parsed)") : r.error().message;
    };
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        // A word too many, for each command.
        {"0 press 1 2\n", "pad.txt:1: unexpected '2' after a button number 1..16 ('press' takes one word)"},
        {"0 release 16 x\n", "pad.txt:1: unexpected 'x' after a button number 1..16 ('release' takes one word)"},
        {"0 hat n e\n",
         "pad.txt:1: unexpected 'e' after a direction (n, ne, e, se, s, sw, w, nw or centre) ('hat' takes one word)"},
        {"0 axis x 0.5 7\n",
         "pad.txt:1: unexpected '7' after an axis (x, y, z, rz) and a value in -1..1 ('axis' takes 2 words)"},
        // A word missing.
        {"0\n", "pad.txt:1: expected a command after the time: axis, press, release or hat"},
        {"0 press\n", "pad.txt:1: 'press' needs a button number 1..16, and the line ends before it"},
        {"0 hat # the direction is in the comment\n", "pad.txt:1: 'hat' needs a direction"},
        {"0 axis x\n", "pad.txt:1: 'axis' needs an axis (x, y, z, rz) and a value in -1..1, and the line ends"},
        {"0 axis\n", "pad.txt:1: 'axis' needs an axis"},
        // Times that are no times: not numbers, not finite, negative, past the clock.
        {"nan press 1\n", "pad.txt:1: expected a time in seconds (0 to 9e9), got 'nan'"},
        {"inf press 1\n", "got 'inf'"},
        {"-0.5 press 1\n", "got '-0.5'"},
        {"9.1e9 press 1\n", "got '9.1e9'"},
        {"0x10 press 1\n", "got '0x10'"},
        // Values out of range, each repeated.
        {"0 press 0\n", "pad.txt:1: expected a button number 1..16, got '0'"},
        {"0 press 17\n", "got '17'"},
        {"0 press -1\n", "got '-1'"},
        {"0 press 1.5\n", "got '1.5'"},
        {"0 press nan\n", "got 'nan'"},
        {"0 axis x 1.0001\n", "pad.txt:1: axis value must be a number in -1..1, got '1.0001'"},
        {"0 axis y -inf\n", "got '-inf'"},
        {"0 axis y nan\n", "got 'nan'"},
        {"0 hat north\n", "pad.txt:1: hat direction must be n, ne, e, se, s, sw, w, nw or centre, got 'north'"},
        // The line number counts blank and comment lines.
        {"# pad\n\n0 press 1\n1 press 1 1\n", "pad.txt:4: unexpected '1'"},
        {"2 press 1\n1 release 1\n", "pad.txt:2: time goes backwards: 1 s comes after a step at 2 s"},
    };
    for (const Case& c : cases)
        EXPECT_NE(err(c.text).find(c.message), std::string::npos) << c.text << " -> " << err(c.text);
    // The edges of each range are accepted: 0 and 9e9 s, buttons 1 and 16, axis values -1 and 1.
    auto ok = parse_controller_script("0 press 1\n0 axis x -1\n0 axis y 1\n9e9 release 16\n", "pad.txt");
    ASSERT_TRUE(ok) << ok.error().message;
    ASSERT_EQ(ok->size(), 4u);
    EXPECT_EQ((*ok)[1].value, -32767);  // -1 * 32767, the descriptor's logical minimum
    EXPECT_EQ((*ok)[3].t, 9'000'000'000'000'000'000);
}

// A script path that names no regular file is refused, never read as an empty script.
TEST(ControllerScript, OnlyRegularFilesAreRead) {
    for (const char* path : {"/", "/dev/null", "/nonexistent/pad.txt"}) {
        auto r = load_controller_script(path);
        ASSERT_FALSE(r) << path;
        EXPECT_EQ(r.error().message.rfind(std::string("controller script: cannot read ") + path + ": ", 0), 0u)
            << r.error().message;
    }
    EXPECT_NE(load_controller_script("/").error().message.find("a directory"), std::string::npos);
    EXPECT_NE(load_controller_script("/dev/null").error().message.find("a character device"), std::string::npos);
}

TEST(SimulatedHid, ReportsFollowTheScriptAndDecodeBack) {
    VirtualClock clock(0);
    auto script = parse_controller_script("0.1 axis x 0.5\n0.1 press 16\n0.2 axis rz -0.25\n0.3 hat s\n");
    ASSERT_TRUE(script);
    auto t = SimulatedHidTransport::create(controller_config(*script), clock, 0);
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_FALSE((*t)->read(0).value());  // nothing before 0.1 s
    clock.set(100'000'000);
    auto r1 = (*t)->read(0).value();
    ASSERT_TRUE(r1);
    EXPECT_EQ(r1->arrival, 100'000'000);  // stamped with the scripted time
    // Both steps at 0.1 s land in one report: x = round(0.5 * 32767) = 16384 = 0x4000 in
    // bytes 0-1, button 16 is bit 15 of the button field at byte 9 (bit 7 of byte 10), the
    // hat (bits 64-67) starts centred at its null value 8.
    const std::vector<std::uint8_t> expected = {0x00, 0x40, 0, 0, 0, 0, 0, 0, 0x08, 0x00, 0x80};
    EXPECT_EQ(r1->data, expected);
    EXPECT_FALSE((*t)->read(0).value());
    clock.set(300'000'000);
    auto r2 = (*t)->read(0).value();
    auto r3 = (*t)->read(0).value();
    ASSERT_TRUE(r2 && r3);
    auto d = hid::parse_report_descriptor(controller_descriptor()).value();
    const hid::Field& axes = d.reports[0].fields[0];
    EXPECT_EQ(hid::logical_value(axes, r2->data, 3), std::lround(-0.25 * 32767));  // rz
    EXPECT_EQ(hid::logical_value(d.reports[0].fields[1], r3->data, 0), 4);  // s: position 4
}

TEST(GenericDriver, MapsAxesButtonsAndTheHat) {
    VirtualClock clock(0);
    auto script = parse_controller_script("0 axis x 1\n0 axis y -0.5\n0 press 2\n0 hat e\n");
    ASSERT_TRUE(script);
    Transport tr;
    tr.hid = std::move(SimulatedHidTransport::create(controller_config(*script), clock, 0).value());
    DeviceDescriptor d;
    d.path = "sim:pad";
    auto dev = hid::GenericDriver().open(d, std::move(tr));
    ASSERT_TRUE(dev) << dev.error().message;
    std::vector<std::string> names;
    for (const auto& c : (*dev)->channels()) names.push_back(c.name);
    EXPECT_EQ(names.front(), "report");
    EXPECT_EQ(names.size(), 1u + 4 + 2 + 16);
    ASSERT_TRUE((*dev)->read_input(0).value());
    std::map<std::string, double> got;
    Sample s;
    while ((*dev)->ring().pop(s))
        if (s.kind != ChannelKind::raw) got[(*dev)->channels()[s.channel].name] = s.value;
    EXPECT_DOUBLE_EQ(got["x"], 1.0);
    EXPECT_NEAR(got["y"], (-16384.0 + 32767) / 65534 * 2 - 1, 1e-12);  // -0.5 -> -16384 of -32767..32767
    EXPECT_DOUBLE_EQ(got["button 2"], 1.0);
    EXPECT_DOUBLE_EQ(got.at("button 1"), 0.0);  // the first report sets every channel
    EXPECT_DOUBLE_EQ(got["hat x"], 1.0);  // east
    EXPECT_DOUBLE_EQ(got["hat y"], 0.0);
    // The script has no more steps: no more reports.
    clock.set(1);
    EXPECT_FALSE((*dev)->read_input(0).value());
}

TEST(GenericDriver, AxisNormalizationAndDeadZone) {
    EXPECT_DOUBLE_EQ(hid::normalize_axis(0, 0, 255, false, 0), -1.0);
    EXPECT_DOUBLE_EQ(hid::normalize_axis(255, 0, 255, false, 0), 1.0);
    EXPECT_DOUBLE_EQ(hid::normalize_axis(128, 0, 256, false, 0), 0.0);
    EXPECT_DOUBLE_EQ(hid::normalize_axis(64, 0, 256, true, 0), 0.25);  // one-sided: pedals
    // A 0.1 dead zone: 0.05 reads 0, 0.55 reads (0.55 - 0.1) / 0.9 = 0.5.
    EXPECT_DOUBLE_EQ(hid::normalize_axis(105, -1000, 1210, false, 0.1), 0.0);
    EXPECT_NEAR(hid::normalize_axis(1550, -1000, 3000, false, 0.1), (0.275 - 0.1) / 0.9, 1e-12);
}

TEST(SimulatedCanBus, VcanSemantics) {
    VirtualClock clock(42);
    SimulatedCanBus bus("vcan0", clock);
    auto a = bus.connect();
    auto b = bus.connect();
    auto own = bus.connect(/*receive_own=*/true);
    CanFrame f;
    f.id = 0x123;
    f.len = 2;
    f.data[0] = 0xAB;
    ASSERT_TRUE(a->write(f));
    // Every other endpoint receives it; the sender does not.
    EXPECT_FALSE(a->read(0).value());
    auto rb = b->read(0).value();
    ASSERT_TRUE(rb);
    EXPECT_EQ(*rb, f);
    EXPECT_EQ(rb->arrival, 42);
    EXPECT_TRUE(own->read(0).value());
    ASSERT_TRUE(own->write(f));
    EXPECT_TRUE(own->read(0).value());  // receive-own: its own frame comes back
    EXPECT_TRUE(b->read(0).value());
    // Filters apply at the receiver: only 0x200..0x2FF.
    const CanFilter flt{0x200, 0x700, false};
    ASSERT_TRUE(b->set_filters(std::span(&flt, 1)));
    ASSERT_TRUE(a->write(f));
    EXPECT_FALSE(b->read(0).value());
    f.id = 0x2A0;
    ASSERT_TRUE(a->write(f));
    EXPECT_TRUE(b->read(0).value());
    CanFrame bad;
    bad.len = 9;
    EXPECT_FALSE(a->write(bad));  // a classic frame carries at most 8 bytes
    // vcan takes any CAN FD length up to 64, DLC lengths or not (a controller would pad).
    CanFrame fd;
    fd.id = 0x2A1;
    fd.fd = true;
    fd.len = 9;
    ASSERT_TRUE(a->write(fd));
    auto rfd = b->read(0).value();
    ASSERT_TRUE(rfd);
    EXPECT_EQ(rfd->len, 9u);
    fd.len = 65;
    EXPECT_FALSE(a->write(fd));
    EXPECT_EQ(bus.frames_sent(), 5u);
}

TEST(SimulatedUsb, InterruptInCompletesWithScriptedReports) {
    VirtualClock clock(0);
    SimulatedUsbTransport usb({}, {{5'000'000, {0x00, 0x14, 0x01}}, {9'000'000, {0x00, 0x14, 0x02}}}, clock, 0);
    UsbTransfer in;
    in.type = UsbTransferType::interrupt;
    in.endpoint = 0x81;
    in.length = 32;
    const std::uint64_t id = usb.submit(in).value();
    EXPECT_FALSE(usb.next_completion(0).value());
    clock.set(5'000'000);
    auto c = usb.next_completion(0).value();
    ASSERT_TRUE(c);
    EXPECT_EQ(c->id, id);
    EXPECT_EQ(c->completed, 5'000'000);
    EXPECT_EQ(c->data, (std::vector<std::uint8_t>{0x00, 0x14, 0x01}));
    UsbTransfer out;
    out.type = UsbTransferType::interrupt;
    out.endpoint = 0x02;
    out.data = {0x01, 0x03, 0x02};  // an LED command
    const std::uint64_t oid = usb.submit(out).value();
    auto oc = usb.next_completion(0).value();
    ASSERT_TRUE(oc);
    EXPECT_EQ(oc->id, oid);
    ASSERT_EQ(usb.sent().size(), 1u);
    EXPECT_EQ(usb.sent()[0].data, out.data);
}

}  // namespace
}  // namespace vergence::sims
