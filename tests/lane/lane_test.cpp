// The virtual hardware lane's tests: the drivers against a real Linux kernel (Debian's, under
// QEMU, booted by sims/vm/vergence-vm). HID gadgets on dummy_hcd are real USB HID devices to
// the kernel: usbhid and hid-generic bind and a hidraw node appears; uhid makes devices from
// recordings; a FunctionFS gadget is a real usbfs device for libusb. The binary runs inside
// the lane (VERGENCE_VM=1, set by the lane's init); anywhere else its tests skip.
#include <gtest/gtest.h>

#include <dirent.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <thread>

#include "devices/hid/descriptor_file.h"
#include "devices/hid/generic_driver.h"
#include "devices/hid/hid_drivers.h"
#include "devices/hid/hidraw_source.h"
#include "devices/hid/sony_driver.h"
#include "devices/hub.h"
#include "devices/record/hid_recorder.h"
#include "devices/usb/libusb_source.h"
#include "devices/usb/xbox360_driver.h"
#include "sims/devices/hid_gadget_peer.h"
#include "sims/devices/simulated_controller.h"
#include "sims/devices/uhid_device.h"
#include "sims/devices/usb_gadget.h"
#include "sims/devices/xbox360_peer.h"
#include "tests/lane/lane.h"
#include "tests/support/process.h"

namespace vergence {
namespace {

using namespace devices;

std::vector<std::uint8_t> file_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

int open_fds() {
    int n = 0;
    if (DIR* d = opendir("/proc/self/fd")) {
        while (readdir(d)) ++n;
        closedir(d);
    }
    return n;
}

int threads() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("Threads:", 0) == 0) return std::atoi(line.c_str() + 8);
    return 0;
}

// A hub on the real clock with every HID and USB driver, and the samples it drained.
struct Runtime {
    SteadyClock clock;
    DeviceHub hub{clock, DeviceHub::Mode::threaded};
    std::vector<std::pair<DeviceHandle, Sample>> samples;
    std::vector<std::string> messages;

    explicit Runtime(bool hid = true, bool usb = false) {
        for (auto& d : hid::hid_drivers()) hub.add_driver(std::move(d));
        hub.add_driver(std::make_unique<usb::Xbox360Driver>());
        hub.set_sample_listener([this](DeviceHandle h, const Sample& s) { samples.emplace_back(h, s); });
        if (hid) {
            hid::HidrawSourceOptions o;
            o.wanted = [this](const DeviceDescriptor& d) { return hub.has_driver(d); };
            hub.add_source(hid::HidrawSource::create(clock, std::move(o)).value());
        }
        if (usb) {
            usb::LibusbSourceOptions o;
            o.wanted = [this](const DeviceDescriptor& d) { return hub.has_driver(d); };
            hub.add_source(usb::LibusbSource::create(clock, std::move(o)).value());
        }
    }
    // Updates until `done` or the timeout; true when done.
    template <class F>
    bool until(F done, Duration timeout = 10 * kNanosPerSecond) {
        const Time end = clock.now() + timeout;
        while (clock.now() < end) {
            hub.update(clock.now());
            for (auto& m : hub.take_messages()) messages.push_back(m);
            if (done()) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        return false;
    }
    std::vector<std::vector<std::uint8_t>> raw() const {
        std::vector<std::vector<std::uint8_t>> out;
        for (const auto& [h, s] : samples)
            if (s.kind == ChannelKind::raw) out.emplace_back(s.raw.bytes.begin(), s.raw.bytes.begin() + s.raw.size);
        return out;
    }
    std::string all_messages() const {
        std::string m;
        for (const auto& x : messages) m += x + "\n";
        return m;
    }
};

// A pad that reports through a HID gadget: the simulated controller's descriptor (1209:0001).
struct HidPad {
    std::unique_ptr<sims::UsbGadget> gadget;
    std::string hidg;
    static HidPad make(const std::string& name, std::vector<std::uint8_t> descriptor, unsigned report_length,
                       std::uint16_t product = 0x0001, const std::string& udc = "dummy_udc.0") {
        HidPad p;
        sims::UsbGadgetConfig c;
        c.name = name;
        c.product = product;
        c.product_name = "Lane Pad";
        c.manufacturer = "Vergence";
        auto g = sims::UsbGadget::create(c);
        EXPECT_TRUE(g) << (g ? "" : g.error().message);
        if (!g) return p;
        p.gadget = std::move(*g);
        EXPECT_TRUE(p.gadget->add_hid("usb0", descriptor, report_length));
        EXPECT_TRUE(p.gadget->bind(udc));
        auto hidg = p.gadget->hidg_path("usb0");
        EXPECT_TRUE(hidg);
        if (hidg) p.hidg = *hidg;
        return p;
    }
};

sims::SimulatedHidConfig pad_config(const std::string& script) {
    return sims::controller_config(sims::parse_controller_script(script).value());
}

// ---- HID over real USB ------------------------------------------------------------------------

TEST(LaneHid, ScriptedReportsArriveInOrderThroughHidrawNoneLost) {
    REQUIRE_LANE();
    std::string script;
    for (int i = 0; i < 40; ++i) {
        const double t = 0.05 + 0.02 * i;
        script += std::to_string(t) + " axis x " + std::to_string((i % 9) / 4.0 - 1.0) + "\n";
        script += std::to_string(t) + (i % 2 ? " release 1\n" : " press 1\n");
        if (i % 5 == 0) script += std::to_string(t) + " hat " + (i % 10 ? "e\n" : "n\n");
    }
    const auto reports = sims::scripted_reports(pad_config(script));
    ASSERT_EQ(reports.size(), 40u);
    HidPad pad = HidPad::make("lane_pad", sims::controller_descriptor(), 11);
    ASSERT_FALSE(pad.hidg.empty());
    Runtime rt;
    DeviceProxy& p = rt.hub.proxy({"", "", "controller"});
    ASSERT_TRUE(rt.until([&] { return !rt.hub.devices().empty(); })) << rt.all_messages();
    EXPECT_EQ(rt.hub.devices()[0].driver, "hid-generic");
    sims::HidGadgetPeer peer(pad.hidg, reports, rt.clock);
    ASSERT_TRUE(peer.start(rt.clock.now()));
    ASSERT_TRUE(rt.until([&] { return rt.raw().size() >= reports.size(); })) << "got " << rt.raw().size();
    EXPECT_TRUE(peer.wait()) << peer.error();
    const auto got = rt.raw();
    ASSERT_EQ(got.size(), reports.size());
    for (std::size_t i = 0; i < reports.size(); ++i) EXPECT_EQ(got[i], reports[i].data) << "report " << i;
    // The decoded button toggles in the script's order: 20 presses and 20 releases.
    std::vector<double> button;
    for (const auto& [h, s] : rt.samples)
        if (rt.hub.devices()[0].channels[s.channel].name == "button 1") button.push_back(s.value);
    ASSERT_EQ(button.size(), 40u);
    for (std::size_t i = 0; i < button.size(); ++i) EXPECT_EQ(button[i], i % 2 ? 0 : 1);
    EXPECT_NEAR(p.axis("x").value(), (39 % 9) / 4.0 - 1.0, 1e-4);
    EXPECT_EQ(p.axis("hat x").value(), 1.0);  // the last hat step (i = 35): east
}

// The DualShock 4's layout on a test ID (the kernel's hid-sony would claim 054c:05c4, then
// fail on f_hid's all-zero calibration): our DualShock 4 driver, registered for that ID.
class TestIdDualShock4 final : public Driver {
public:
    std::string_view name() const override { return "sony-dualshock4"; }
    std::vector<ProbeKey> probes() const override {
        ProbeKey k;
        k.transport = TransportKind::hid;
        k.vendor = 0x1209;
        k.product = 0x0005;
        return {k};
    }
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport t) override {
        return hid::DualShock4Driver().open(d, std::move(t));
    }
};

TEST(LaneHid, DualShock4LayoutThroughTheKernel) {
    REQUIRE_LANE();
    const auto desc = file_bytes(test::source_dir() + "/tests/data/hid/PS4ControllerUSB.rdesc.bin");
    HidPad pad = HidPad::make("lane_ds4", desc, 64, 0x0005);
    ASSERT_FALSE(pad.hidg.empty());
    Runtime rt;
    rt.hub.add_driver(std::make_unique<TestIdDualShock4>());
    ASSERT_TRUE(rt.until([&] { return !rt.hub.devices().empty(); })) << rt.all_messages();
    EXPECT_EQ(rt.hub.devices()[0].driver, "sony-dualshock4");
    std::vector<std::uint8_t> r(64, 0);
    r[0] = 0x01;
    r[1] = 255;  // left x
    r[2] = 128;
    r[3] = r[4] = 128;
    r[5] = 0x08 | 0x40;  // hat centred, circle
    r[9] = 255;  // R2
    r[22] = 0x20;  // accel y = 8192
    sims::HidGadgetPeer peer(pad.hidg, {{0, r}}, rt.clock);
    ASSERT_TRUE(peer.start(rt.clock.now()));
    DeviceProxy& p = rt.hub.proxy({"", "", "controller"});
    // The report's samples cross the ring one by one: wait for its last one (the IMU) too.
    ASSERT_TRUE(rt.until([&] { return p.button("circle") && p.last("imu") && p.last("imu")->imu.accel_mps2.y != 0; }))
        << rt.all_messages();
    EXPECT_EQ(p.axis("left x").value(), 1.0);
    EXPECT_EQ(p.axis("r2").value(), 1.0);
    // f_hid answers GET_REPORT with zeros: the driver says so and uses the nominal scale.
    bool warned = false;
    for (const auto& m : rt.messages) warned |= m.find("no motion calibration") != std::string::npos;
    EXPECT_TRUE(warned) << rt.all_messages();
    // Nominal accelerometer scale: 4 g over 32767 counts.
    EXPECT_NEAR(p.last("imu")->imu.accel_mps2.y, 8192.0 * 4 / 32767 * 9.80665, 1e-9);
}

TEST(LaneHid, UnplugAndReplugTwentyTimes) {
    REQUIRE_LANE();
    HidPad pad = HidPad::make("lane_hotplug", sims::controller_descriptor(), 11);
    ASSERT_FALSE(pad.hidg.empty());
    Runtime rt;
    DeviceProxy& p = rt.hub.proxy({"", "", "controller"});
    int fds = -1, thr = -1;
    for (int cycle = 0; cycle < 20; ++cycle) {
        // Plugged: reports flow (x alternates so every report is news).
        const double x = cycle % 2 ? 0.5 : -0.5;
        const auto reports = sims::scripted_reports(pad_config("0 axis x " + std::to_string(x) + "\n0 press 2\n"));
        ASSERT_TRUE(rt.until([&] { return p.connected(); })) << "cycle " << cycle << ": " << rt.all_messages();
        sims::HidGadgetPeer peer(pad.hidg, reports, rt.clock);
        ASSERT_TRUE(peer.start(rt.clock.now()));
        ASSERT_TRUE(rt.until([&] { return p.axis("x") && std::abs(*p.axis("x") - x) < 1e-3; }))
            << "cycle " << cycle << ": x " << p.axis("x").value_or(9);
        peer.stop();
        if (cycle == 1) fds = open_fds(), thr = threads();
        // Unplugged: noticed within a second; the last values stay, flagged disconnected.
        ASSERT_TRUE(pad.gadget->unbind());
        const Time t0 = rt.clock.now();
        ASSERT_TRUE(rt.until([&] { return !p.connected(); }, 3 * kNanosPerSecond)) << "cycle " << cycle;
        EXPECT_LT(rt.clock.now() - t0, kNanosPerSecond) << "cycle " << cycle;
        EXPECT_NEAR(p.axis("x").value(), x, 1e-3);
        EXPECT_TRUE(p.button("button 2"));
        ASSERT_TRUE(pad.gadget->bind("dummy_udc.0"));
    }
    // Nothing leaks over the cycles: the same descriptors and threads as after the second.
    ASSERT_TRUE(rt.until([&] { return p.connected(); }));
    EXPECT_EQ(p.binds(), 21u);  // the first plug and twenty replugs
    EXPECT_LE(open_fds(), fds + 2);
    EXPECT_EQ(threads(), thr);
}

// ---- uhid: recordings through a real kernel -------------------------------------------------------

// The samples a driver makes of a recording's events straight from the file (a simulated
// transport sending them), as (channel, value) for axes and buttons.
std::vector<std::pair<std::string, double>> decoded_from_file(Driver& driver, const record::HidRecordedDevice& d) {
    VirtualClock clock(0);
    sims::SimulatedHidConfig c;
    c.info = d.info;
    c.descriptor = d.descriptor;
    for (const auto& e : d.events) c.raw_reports.push_back({e.t + 1, e.data});
    c.features = d.features;
    Transport t;
    t.hid = std::move(sims::SimulatedHidTransport::create(c, clock, 0).value());
    DeviceDescriptor dd;
    dd.path = "file";
    auto dev = driver.open(dd, std::move(t)).value();
    clock.set(d.events.back().t + kNanosPerSecond);
    std::vector<std::pair<std::string, double>> out;
    while (dev->read_input(0).value()) {
        Sample s;
        while (dev->ring().pop(s))
            if (s.kind == ChannelKind::axis || s.kind == ChannelKind::button)
                out.emplace_back(dev->channels()[s.channel].name, s.value);
    }
    return out;
}

std::vector<std::pair<std::string, double>> decoded_live(const Runtime& rt) {
    std::vector<std::pair<std::string, double>> out;
    const auto list = rt.hub.devices();
    for (const auto& [h, s] : rt.samples)
        if (s.kind == ChannelKind::axis || s.kind == ChannelKind::button)
            out.emplace_back(list.at(0).channels[s.channel].name, s.value);
    return out;
}

TEST(LaneUhid, ARecordedGamepadReplaysThroughTheKernel) {
    REQUIRE_LANE();
    auto rec = record::read_hid_recording(test::source_dir() + "/tests/replay/controller-flight/controller.hid");
    ASSERT_TRUE(rec) << rec.error().message;
    const record::HidRecordedDevice& d = rec->devices.at(0);
    Runtime rt;
    auto dev = sims::UhidDevice::create(d.info, d.descriptor, d.features);
    ASSERT_TRUE(dev) << dev.error().message;
    ASSERT_TRUE(rt.until([&] { return !rt.hub.devices().empty() && (*dev)->opened(); })) << rt.all_messages();
    EXPECT_EQ(rt.hub.devices()[0].driver, "hid-generic");
    // Played faster than recorded (a tenth of the gaps), in order.
    std::vector<record::HidEvent> events = d.events;
    for (auto& e : events) e.t /= 10;
    ASSERT_TRUE((*dev)->play(events, rt.clock, rt.clock.now()));
    ASSERT_TRUE(rt.until([&] { return rt.raw().size() >= events.size(); })) << rt.raw().size();
    hid::GenericDriver generic;
    EXPECT_EQ(decoded_live(rt), decoded_from_file(generic, d));
    EXPECT_EQ(rt.raw().size(), events.size());
}

TEST(LaneUhid, ADualShock4RecordingThroughHidSonyAndHidraw) {
    REQUIRE_LANE();
    // A recording of a USB DualShock 4, with the feature reports its drivers ask for: the
    // calibration (0x02), and for the kernel's hid-sony the MAC address (0x81) and the
    // firmware version (0xa3). hid-sony binds to 054c:05c4 and reads them through uhid.
    record::HidRecordedDevice d;
    d.info.name = "Sony Interactive Entertainment Wireless Controller";
    d.info.bus = 3;
    d.info.vendor = hid::kSonyVendor;
    d.info.product = hid::kDualShock4;
    d.descriptor = file_bytes(test::source_dir() + "/tests/data/hid/PS4ControllerUSB.rdesc.bin");
    std::vector<std::uint8_t> cal(37, 0);
    cal[0] = 0x02;
    const std::int16_t v[] = {0,   0,   0,    8000,  -8000, 8000,  -8000, 8000, -8000,
                              500, 500, 8192, -8192, 8192,  -8192, 8192,  -8192};
    std::memcpy(&cal[1], v, sizeof v);
    d.features[0x02] = cal;
    d.features[0x81] = {0x81, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
    d.features[0xa3] = std::vector<std::uint8_t>(49, 0);
    d.features[0xa3][0] = 0xa3;
    for (int i = 0; i < 50; ++i) {
        std::vector<std::uint8_t> r(64, 0);
        r[0] = 0x01;
        r[1] = static_cast<std::uint8_t>(i * 5);
        r[2] = r[3] = r[4] = 128;
        r[5] = static_cast<std::uint8_t>(0x08 | (i % 2 ? 0x20 : 0));
        const std::uint16_t ts = static_cast<std::uint16_t>(i * 750);
        std::memcpy(&r[10], &ts, 2);
        const std::int16_t g = static_cast<std::int16_t>(16 * i), a = 8192;
        std::memcpy(&r[13], &g, 2);
        std::memcpy(&r[21], &a, 2);
        d.events.push_back({static_cast<Duration>(i) * 4 * kNanosPerMilli, r});
    }
    Runtime rt;
    DeviceProxy& p = rt.hub.proxy({"", "", "controller"});
    auto dev = sims::UhidDevice::create(d.info, d.descriptor, d.features);
    ASSERT_TRUE(dev) << dev.error().message;
    ASSERT_TRUE(rt.until([&] { return !rt.hub.devices().empty() && (*dev)->opened(); })) << rt.all_messages();
    EXPECT_EQ(rt.hub.devices()[0].driver, "sony-dualshock4");
    EXPECT_GE((*dev)->feature_requests(), 2u);  // hid-sony's, then ours through HIDIOCGFEATURE
    ASSERT_TRUE((*dev)->play(d.events, rt.clock, rt.clock.now()));
    ASSERT_TRUE(rt.until([&] { return rt.raw().size() >= d.events.size(); })) << rt.raw().size();
    hid::DualShock4Driver ds4;
    EXPECT_EQ(decoded_live(rt), decoded_from_file(ds4, d));
    // The calibration came through the kernel: pitch 16 * 49 counts at 1000 * 1024 / 16000.
    ASSERT_TRUE(p.last("imu"));
    EXPECT_NEAR(p.last("imu")->imu.gyro_radps.x, 16.0 * 49 * 1000 / 16000 * M_PI / 180, 1e-9);
    for (const auto& m : rt.messages) EXPECT_EQ(m.find("calibration"), std::string::npos) << m;
}

// ---- libusb: the wired Xbox 360 protocol over FunctionFS ---------------------------------------------

struct XboxPad {
    std::unique_ptr<sims::UsbGadget> gadget;
    std::unique_ptr<sims::Xbox360Peer> peer;
    XboxPad() = default;
    XboxPad(XboxPad&&) = default;
    static XboxPad make(const std::string& udc = "dummy_udc.0") {
        XboxPad x;
        sims::UsbGadgetConfig c;
        c.name = "lane_xbox";
        c.vendor = usb::kMicrosoftVendor;
        c.product = usb::kXbox360Controller;
        c.manufacturer = "Lane";
        c.product_name = "Xbox 360 Controller";
        x.gadget = sims::UsbGadget::create(c).value();
        EXPECT_TRUE(x.gadget->add_ffs("xbox"));
        auto p = sims::Xbox360Peer::create("xbox", "/dev/ffs-xbox");
        EXPECT_TRUE(p) << (p ? "" : p.error().message);
        if (!p) return x;
        x.peer = std::move(*p);
        EXPECT_TRUE(x.gadget->bind(udc));
        return x;
    }
    ~XboxPad() {
        if (gadget) (void)gadget->unbind();
        peer.reset();  // before the gadget goes: the functionfs mount must be gone first
    }
};

TEST(LaneUsb, Xbox360PadThroughLibusbWithRumbleLedAndReplug) {
    REQUIRE_LANE();
    XboxPad pad = XboxPad::make();
    ASSERT_TRUE(pad.peer);
    std::vector<sims::RawHidReport> script;
    for (int i = 0; i < 30; ++i)
        script.push_back({static_cast<Duration>(i) * 10 * kNanosPerMilli,
                          sims::xbox360_report(static_cast<std::int16_t>(i * 1000), -32767, 0, 16384,
                                               static_cast<std::uint8_t>(i * 8), 255, i == 29 ? 0x10 : 0x00,
                                               i == 29 ? 0x11 : 0x00)});
    Runtime rt(false, true);
    ASSERT_TRUE(rt.until([&] { return !rt.hub.devices().empty(); })) << rt.all_messages();
    const auto dev = rt.hub.devices()[0];
    EXPECT_EQ(dev.driver, "xbox360");
    ASSERT_TRUE(pad.peer->start(script, rt.clock, rt.clock.now()));
    DeviceProxy& p = rt.hub.proxy({"", "", "controller"});
    ASSERT_TRUE(rt.until([&] { return p.button("a") && p.button("start"); })) << rt.all_messages();
    EXPECT_NEAR(p.axis("left x").value(), 29000.0 / 32767, 1e-9);
    EXPECT_NEAR(p.axis("left y").value(), 1.0, 1e-9);  // -32767 sent: down
    EXPECT_NEAR(p.axis("right y").value(), -16384.0 / 32767, 1e-9);
    EXPECT_NEAR(p.axis("lt").value(), 232.0 / 255, 1e-9);
    EXPECT_EQ(p.axis("rt").value(), 1.0);
    EXPECT_TRUE(p.button("lb"));
    EXPECT_FALSE(p.button("b"));
    // Every scripted report arrived, in order (the idle repeats of the last come after).
    std::vector<std::vector<std::uint8_t>> got;
    for (const auto& r : rt.raw())
        if (got.empty() || got.back() != r) got.push_back(r);
    ASSERT_GE(got.size(), script.size());
    for (std::size_t i = 0; i < script.size(); ++i) EXPECT_EQ(got[i], script[i].data) << "report " << i;
    // Outputs reach the pad: the LED the driver set on open, then rumble and another LED.
    ASSERT_TRUE(rt.hub.set_output(dev.handle, "rumble strong", 1.0));
    ASSERT_TRUE(rt.hub.set_output(dev.handle, "rumble weak", 0.5));
    ASSERT_TRUE(rt.hub.set_output(dev.handle, "led", 6));
    ASSERT_TRUE(rt.until([&] { return pad.peer->received().size() >= 4; }));
    const auto out = pad.peer->received();
    EXPECT_EQ(out[0], usb::xbox360_led(2));
    EXPECT_EQ(out[1], usb::xbox360_rumble(255, 0));
    EXPECT_EQ(out[2], usb::xbox360_rumble(255, 128));
    EXPECT_EQ(out[3], usb::xbox360_led(6));
    // Unplug and replug, twenty times: noticed within a second, rebound each time.
    for (int cycle = 0; cycle < 20; ++cycle) {
        ASSERT_TRUE(pad.gadget->unbind());
        const Time t0 = rt.clock.now();
        ASSERT_TRUE(rt.until([&] { return !p.connected(); }, 3 * kNanosPerSecond)) << "cycle " << cycle;
        EXPECT_LT(rt.clock.now() - t0, kNanosPerSecond);
        EXPECT_TRUE(p.button("a"));  // the last value stays
        ASSERT_TRUE(pad.gadget->bind("dummy_udc.0"));
        ASSERT_TRUE(rt.until([&] { return p.connected(); })) << "cycle " << cycle << ": " << rt.all_messages();
    }
    EXPECT_EQ(p.binds(), 21u);
}

// ---- the udev rule, applied by a real udevd ----------------------------------------------------------

// udevd reads /run/udev/rules.d too: the project's rule goes there for the test.
std::string udev_tags(const std::string& node) {
    test::run_process({"udevadm", "settle", "--timeout=10"});
    const auto r = test::run_process({"udevadm", "info", "--query=property", node});
    for (const auto& l : test::lines(r.out))
        if (l.rfind("TAGS=", 0) == 0) return l;
    return "";
}

TEST(LaneUdev, TheRuleTagsControllersForTheSeatAndNotKeyboards) {
    REQUIRE_LANE();
    ASSERT_EQ(test::run_process({"mkdir", "-p", "/run/udev/rules.d"}).exit_code, 0);
    ASSERT_EQ(test::run_process({"cp", test::source_dir() + "/udev/70-vergence.rules", "/run/udev/rules.d/"}).exit_code,
              0);
    ASSERT_EQ(test::run_process({"udevadm", "control", "--reload"}).exit_code, 0);
    auto node_of = [](const std::string& name) {
        // The hidraw node whose HID device carries this gadget's product name.
        for (int i = 0; i < 8; ++i) {
            std::ifstream in("/sys/class/hidraw/hidraw" + std::to_string(i) + "/device/uevent");
            std::string text{std::istreambuf_iterator<char>(in), {}};
            if (text.find(name) != std::string::npos) return "/dev/hidraw" + std::to_string(i);
        }
        return std::string();
    };
    {
        // A joystick on an ID the rule does not list: matched by its descriptor.
        auto desc = hid::read_descriptor_file(test::source_dir() + "/tests/data/hid/flight_stick.hex").value();
        HidPad pad = HidPad::make("udev_stick", desc, 7, 0x0007);
        std::string node;
        for (int k = 0; k < 100 && node.empty(); ++k, std::this_thread::sleep_for(std::chrono::milliseconds(20)))
            node = node_of("Vergence Lane Pad");
        ASSERT_FALSE(node.empty());
        EXPECT_NE(udev_tags(node).find(":uaccess:"), std::string::npos) << udev_tags(node);
    }
    {
        // A keyboard: not tagged, its keys stay private.
        auto desc = hid::read_descriptor_file(test::source_dir() + "/tests/data/hid/arrays.hex").value();
        HidPad pad = HidPad::make("udev_keyboard", desc, 9, 0x0008);
        std::string node;
        for (int k = 0; k < 100 && node.empty(); ++k, std::this_thread::sleep_for(std::chrono::milliseconds(20)))
            node = node_of("Vergence Lane Pad");
        ASSERT_FALSE(node.empty());
        EXPECT_EQ(udev_tags(node).find(":uaccess:"), std::string::npos) << udev_tags(node);
    }
    {
        // The Xbox 360 pad's usbfs node.
        XboxPad xbox = XboxPad::make();
        ASSERT_TRUE(xbox.peer);
        std::string node;
        for (int k = 0; k < 100 && node.empty(); ++k, std::this_thread::sleep_for(std::chrono::milliseconds(20)))
            for (const auto& d : usb::enumerate_usb())
                if (d.vendor == usb::kMicrosoftVendor) {
                    char b[32];
                    std::snprintf(b, sizeof b, "/dev/bus/usb/%s", d.path.substr(4).c_str());
                    node = b;
                }
        ASSERT_FALSE(node.empty());
        EXPECT_NE(udev_tags(node).find(":uaccess:"), std::string::npos) << node << ": " << udev_tags(node);
    }
    test::run_process({"rm", "/run/udev/rules.d/70-vergence.rules"});
    test::run_process({"udevadm", "control", "--reload"});
}

// ---- the command line in the lane -----------------------------------------------------------------

TEST(LaneCli, DevicesListsTheGadgetsWithTheirDrivers) {
    REQUIRE_LANE();
    HidPad pad = HidPad::make("lane_cli_pad", sims::controller_descriptor(), 11, 0x0001, "dummy_udc.0");
    XboxPad xbox = XboxPad::make("dummy_udc.1");
    ASSERT_TRUE(xbox.peer);
    // Give the kernel a moment to enumerate both.
    const Time end = SteadyClock().now() + 5 * kNanosPerSecond;
    test::ProcessResult r;
    while (SteadyClock().now() < end) {
        r = test::run_process({test::vergence_binary(), "devices", "--hid", "--usb"});
        if (r.out.find("driver hid-generic") != std::string::npos && r.out.find("driver xbox360") != std::string::npos)
            break;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("[hid 1209:0001, usage 0001:0005]  driver hid-generic"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("[usb 045e:028e, interface 0 class ff/5d/01]  driver xbox360"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vergence
