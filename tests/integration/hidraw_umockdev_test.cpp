// The real hidraw path, under umockdev (Debian's 0.17): hidapi's hidraw backend enumerates
// an emulated DualShock 4 through libudev and sysfs, opens its /dev/hidraw node, reads the
// report descriptor and the calibration feature report through the node's ioctls, and reads
// its input reports; the hub binds the DualShock 4 driver to it, and a udev monitor sees it
// come, go and come back. The test binary runs under umockdev-wrapper (its ctest command
// says so); elsewhere it skips.
#include <gtest/gtest.h>

#include <grp.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <umockdev.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <thread>

#include "devices/hid/hid_drivers.h"
#include "devices/hid/hidraw_node.h"
#include "devices/hid/hidraw_source.h"
#include "devices/hid/sony_driver.h"
#include "devices/hub.h"
#include "tests/support/process.h"

namespace vergence::devices::hid {
namespace {

std::vector<std::uint8_t> ds4_descriptor() {
    std::ifstream in(test::source_dir() + "/tests/data/hid/PS4ControllerUSB.rdesc.bin", std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

std::string hex(std::span<const std::uint8_t> b, bool upper = false) {
    std::string s;
    char buf[4];
    for (std::uint8_t c : b) {
        std::snprintf(buf, sizeof buf, upper ? "%02X" : "%02x", c);
        s += buf;
    }
    return s;
}

// A USB DualShock 4 input report (drivers/hid/hid-playstation.c's layout): left stick at
// (sx, 128), cross pressed when `cross`, gyro pitch `gyro` counts, accel y 8192 counts.
std::vector<std::uint8_t> ds4_report(std::uint8_t sx, bool cross, std::int16_t gyro, std::uint16_t ts) {
    std::vector<std::uint8_t> b(64, 0);
    b[0] = 0x01;
    b[1] = sx;
    b[2] = b[3] = b[4] = 128;
    b[5] = static_cast<std::uint8_t>(0x08 | (cross ? 0x20 : 0));  // hat centred
    b[10] = static_cast<std::uint8_t>(ts);
    b[11] = static_cast<std::uint8_t>(ts >> 8);
    b[13] = static_cast<std::uint8_t>(gyro);
    b[14] = static_cast<std::uint8_t>(gyro >> 8);
    b[21] = 0x00;
    b[22] = 0x20;  // accel y = 8192
    return b;
}

// The DualShock 4's calibration (feature 0x02): gyro plus/minus +-8000 with speeds 500,
// accelerometer +-8192; so pitch is numer 1000 * 1024 over denom 16000.
std::vector<std::uint8_t> ds4_calibration() {
    std::vector<std::uint8_t> b(37, 0);
    b[0] = 0x02;
    auto put = [&](std::size_t at, int v) {
        b[at] = static_cast<std::uint8_t>(v);
        b[at + 1] = static_cast<std::uint8_t>(v >> 8);
    };
    for (std::size_t i = 0; i < 3; ++i) {
        put(7 + 4 * i, 8000);
        put(9 + 4 * i, -8000);
        put(23 + 4 * i, 8192);
        put(25 + 4 * i, -8192);
    }
    put(19, 500);
    put(21, 500);
    return b;
}

// umockdev's script format: 'r <ms> <data>', bytes below 32 escaped as '^' and the byte plus
// 64, '^' itself as "^`" (script-format.txt says "<= 32", but a space reads back verbatim).
std::string script_line(int delay_ms, std::span<const std::uint8_t> data) {
    std::string s = "r " + std::to_string(delay_ms) + " ";
    for (std::uint8_t c : data) {
        if (c < 32) s += '^', s += static_cast<char>(c + 64);
        else if (c == '^') s += "^`";
        else s += static_cast<char>(c);
    }
    return s + "\n";
}

class HidrawUmockdev : public ::testing::Test {
protected:
    void SetUp() override {
        // umockdev_in_mock_environment() answers false under 0.17's wrapper: look for the
        // preload library the wrapper puts in place.
        const char* preload = std::getenv("LD_PRELOAD");
        if (!preload || !std::strstr(preload, "libumockdev-preload"))
            GTEST_SKIP() << "needs umockdev-wrapper (its ctest command runs it so)";
        testbed_ = umockdev_testbed_new();
        dir_ = test::scratch_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    }
    void TearDown() override {
        if (testbed_) g_object_unref(testbed_);
    }

    // Adds hidraw<n> under a USB interface of its own, with `descriptor` in sysfs and the
    // node's ioctls, and `reports` to read (10 ms apart). Returns the hidraw device's syspath.
    std::string add_device(int n, const std::vector<std::uint8_t>& descriptor, std::uint16_t vendor,
                           std::uint16_t product, const std::vector<std::vector<std::uint8_t>>& reports,
                           const std::vector<std::uint8_t>& feature = {}) {
        char ids[64];
        std::snprintf(ids, sizeof ids, "%04X:%04X.%04X", vendor, product, n + 1);
        // Each device on its own USB port: 1-1, 1-2, ...
        const std::string port = "1-" + std::to_string(n + 1);
        const std::string usb_dev = "/devices/pci0000:00/0000:00:14.0/usb1/" + port;
        const std::string iface = usb_dev + "/" + port + ":1.0";
        const std::string hid = iface + "/0003:" + ids;
        const std::string raw = hid + "/hidraw/hidraw" + std::to_string(n);
        char hid_id[64], usb[64];
        std::snprintf(hid_id, sizeof hid_id, "0003:%08X:%08X", vendor, product);
        std::snprintf(usb, sizeof usb, "A: idVendor=%04x\nA: idProduct=%04x\n", vendor, product);
        const std::string node = "/dev/hidraw" + std::to_string(n);
        const std::string text =
            "P: " + raw + "\nN: hidraw" + std::to_string(n) + "\nL: device=../../\nE: DEVNAME=" + node +
            "\nE: MAJOR=241\nE: MINOR=" + std::to_string(n) + "\nE: SUBSYSTEM=hidraw\nA: dev=241:" + std::to_string(n) +
            "\n\n" + "P: " + hid + "\nE: HID_ID=" + hid_id + "\nE: HID_NAME=Test Device " + std::to_string(n) +
            "\nE: HID_PHYS=usb-0000:00:14.0-1/input" + std::to_string(n) +
            "\nE: HID_UNIQ=\nE: SUBSYSTEM=hid\nH: report_descriptor=" + hex(descriptor) + "\n\n" + "P: " + iface +
            "\nE: DEVTYPE=usb_interface\nE: SUBSYSTEM=usb\nA: bInterfaceNumber=00" + "\n\nP: " + usb_dev +
            "\nE: DEVTYPE=usb_device\nE: SUBSYSTEM=usb\n" + usb +
            "A: manufacturer=Test Maker\nA: product=Test Device\nA: bcdDevice=0100\n";
        GError* err = nullptr;
        EXPECT_TRUE(umockdev_testbed_add_from_string(testbed_, text.c_str(), &err)) << (err ? err->message : "");
        // The node's ioctls: descriptor size, the descriptor (struct hidraw_report_descriptor:
        // size then 4096 bytes), bus and IDs, and the calibration feature report.
        const std::string ioctl_file = dir_ + "/hidraw" + std::to_string(n) + ".ioctl";
        {
            std::ofstream io(ioctl_file);
            const auto size = static_cast<std::uint32_t>(descriptor.size());
            const std::uint8_t le[4] = {static_cast<std::uint8_t>(size), static_cast<std::uint8_t>(size >> 8), 0, 0};
            std::vector<std::uint8_t> desc(4096, 0);
            std::copy(descriptor.begin(), descriptor.end(), desc.begin());
            const std::uint8_t info[8] = {3,
                                          0,
                                          0,
                                          0,
                                          static_cast<std::uint8_t>(vendor),
                                          static_cast<std::uint8_t>(vendor >> 8),
                                          static_cast<std::uint8_t>(product),
                                          static_cast<std::uint8_t>(product >> 8)};
            io << "HIDIOCGRDESCSIZE 0 " << hex(le, true) << "\n";
            io << "HIDIOCGRDESC 0 " << hex(le, true) << hex(desc, true) << "\n";
            io << "HIDIOCGRAWINFO 0 " << hex(info, true) << "\n";
            if (!feature.empty()) io << "HIDIOCGFEATURE " << feature.size() << " " << hex(feature, true) << "\n";
        }
        EXPECT_TRUE(umockdev_testbed_load_ioctl(testbed_, node.c_str(), ioctl_file.c_str(), &err))
            << (err ? err->message : "");
        const std::string script_file = dir_ + "/hidraw" + std::to_string(n) + ".script";
        {
            std::ofstream sc(script_file, std::ios::binary);
            // Reads need a delay above 0, or consecutive reports arrive glued into one read.
            sc << script_line(50, reports.front());
            for (std::size_t i = 1; i < reports.size(); ++i) sc << script_line(10, reports[i]);
        }
        EXPECT_TRUE(umockdev_testbed_load_script(testbed_, node.c_str(), script_file.c_str(), &err))
            << (err ? err->message : "");
        return "/sys" + raw;
    }

    // Updates the hub until `done` holds or five seconds pass.
    template <class F>
    bool until(DeviceHub& hub, Clock& clock, F done) {
        const Time end = clock.now() + 5 * kNanosPerSecond;
        while (clock.now() < end) {
            hub.update(clock.now());
            for (const std::string& m : hub.take_messages()) messages_.push_back(m);
            if (done()) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return false;
    }

    UMockdevTestbed* testbed_ = nullptr;
    std::string dir_;
    std::vector<std::string> messages_;
};

TEST_F(HidrawUmockdev, EnumerationKeepsOneEntryPerNodeWithTheGamepadUsage) {
    // Two top-level collections, Consumer Control first: hidapi lists the node twice.
    const std::vector<std::uint8_t> two = {0x05, 0x0c, 0x09, 0x01, 0xa1, 0x01, 0x85, 0x01, 0x15, 0x00, 0x25,
                                           0x01, 0x75, 0x01, 0x95, 0x08, 0x0a, 0x23, 0x02, 0x81, 0x02, 0xc0,
                                           0x05, 0x01, 0x09, 0x05, 0xa1, 0x01, 0x85, 0x02, 0x09, 0x30, 0x15,
                                           0x00, 0x26, 0xff, 0x00, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02, 0xc0};
    add_device(0, two, 0x1209, 0x0002, {{0x02, 0x80}});
    const auto list = enumerate_hidraw();
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].descriptor.path, "/dev/hidraw0");
    EXPECT_EQ(list[0].descriptor.usage_page, 0x01);
    EXPECT_EQ(list[0].descriptor.usage, 0x05);
    EXPECT_EQ(list[0].descriptor.vendor, 0x1209);
    EXPECT_EQ(list[0].descriptor.bus, 3);
}

TEST_F(HidrawUmockdev, TheTransportReadsTheDescriptorFeaturesAndReports) {
    const auto desc = ds4_descriptor();
    add_device(0, desc, kSonyVendor, kDualShock4, {ds4_report(10, true, 0, 0), ds4_report(20, false, 0, 375)},
               ds4_calibration());
    SteadyClock clock;
    auto t = HidapiTransport::open("/dev/hidraw0", clock);
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_EQ((*t)->report_descriptor().value(), desc);  // HIDIOCGRDESC
    EXPECT_EQ((*t)->info().vendor, kSonyVendor);  // HIDIOCGRAWINFO
    EXPECT_EQ((*t)->info().product, kDualShock4);
    auto f = (*t)->get_feature(0x02, 37);
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_EQ(*f, ds4_calibration());
    std::vector<std::vector<std::uint8_t>> got;
    for (int i = 0; i < 40 && got.size() < 2; ++i) {
        auto r = (*t)->read(100 * kNanosPerMilli);
        ASSERT_TRUE(r) << r.error().message;
        if (*r) got.push_back((*r)->data);
    }
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0], ds4_report(10, true, 0, 0));
    EXPECT_EQ(got[1], ds4_report(20, false, 0, 375));
}

TEST_F(HidrawUmockdev, TheHubBindsTheDualShock4DriverThroughHidapi) {
    add_device(0, ds4_descriptor(), kSonyVendor, kDualShock4,
               {ds4_report(0, false, 0, 0), ds4_report(255, true, 1600, 375), ds4_report(255, true, 1600, 750)},
               ds4_calibration());
    SteadyClock clock;
    DeviceHub hub(clock, DeviceHub::Mode::threaded);
    for (auto& d : hid_drivers()) hub.add_driver(std::move(d));
    HidrawSourceOptions o;
    o.wanted = [&](const DeviceDescriptor& d) { return hub.has_driver(d); };
    hub.add_source(HidrawSource::create(clock, o).value());
    DeviceProxy& pad = hub.proxy({"", "", "controller"});
    ASSERT_TRUE(until(hub, clock, [&] { return pad.button("cross") && pad.axis("left x") == 1.0; }))
        << "connected " << pad.connected() << "; messages: " << (messages_.empty() ? "" : messages_[0]);
    const auto list = hub.devices();
    ASSERT_EQ(list.size(), 1u);
    EXPECT_EQ(list[0].driver, "sony-dualshock4");
    EXPECT_EQ(list[0].descriptor.path, "/dev/hidraw0");
    // The calibration came through HIDIOCGFEATURE: 1600 counts * 1000 * 1024 / 16000 units
    // of 1/1024 deg/s = 100 deg/s.
    const auto imu = pad.last("imu");
    ASSERT_TRUE(imu);
    EXPECT_NEAR(imu->imu.gyro_radps.x, 100.0 * std::numbers::pi / 180.0, 1e-9);
    for (const std::string& m : messages_) EXPECT_EQ(m.find("calibration"), std::string::npos) << m;
}

TEST_F(HidrawUmockdev, TheCommandLineReadsTheNode) {
    // The vergence process inherits the testbed (LD_PRELOAD and UMOCKDEV_DIR).
    add_device(0, ds4_descriptor(), kSonyVendor, kDualShock4, {ds4_report(0, false, 0, 0)}, ds4_calibration());
    const auto decoded = test::run_process({test::vergence_binary(), "hid-decode", "--json", "/dev/hidraw0"});
    ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
    std::ifstream want(test::source_dir() + "/tests/data/hid/PS4ControllerUSB.rdesc.layout.json");
    EXPECT_EQ(nlohmann::json::parse(decoded.out), nlohmann::json::parse(want));  // as from the captured file
    const auto listed = test::run_process({test::vergence_binary(), "devices", "--hid"});
    ASSERT_EQ(listed.exit_code, 0) << listed.err;
    EXPECT_NE(listed.out.find("/dev/hidraw0"), std::string::npos) << listed.out;
    EXPECT_NE(listed.out.find("[hid 054c:05c4, usage 0001:0005]  driver sony-dualshock4"), std::string::npos)
        << listed.out;
}

// A node the user may read but not write: the transport opens it O_RDWR (as hidapi does), so
// the start check asks for that access and names the udev rule, while hid-decode, which only
// reads, still opens it. (The check opened it read-only, and the device failed later.)
// umockdev's node is a pseudo-terminal behind a link; made readable by all and writable by
// none but root, and checked as nobody when the test runs as root.
TEST_F(HidrawUmockdev, ANodeReadableButNotWritableIsRefusedForTheTransportOnly) {
    add_device(3, ds4_descriptor(), kSonyVendor, kDualShock4, {ds4_report(0, false, 0, 0)}, ds4_calibration());
    const std::string root = umockdev_testbed_get_root_dir(testbed_);
    char pty[256] = {};
    ASSERT_GT(::readlink((root + "/dev/hidraw3").c_str(), pty, sizeof pty - 1), 0);
    ASSERT_EQ(::chmod(pty, 0444), 0) << pty;
    // What nobody needs to reach the testbed: its folders, and the ioctl sockets to connect to.
    ASSERT_EQ(::chmod(root.c_str(), 0755), 0);
    for (const auto& e : std::filesystem::recursive_directory_iterator(root + "/ioctl"))
        std::filesystem::permissions(e.path(), std::filesystem::perms::all, std::filesystem::perm_options::add);
    int out[2];
    ASSERT_EQ(::pipe(out), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0))
            _exit(3);
        const Status rw = check_hidraw_node("/dev/hidraw3");
        const Status r = check_hidraw_node("/dev/hidraw3", HidrawAccess::read);
        const std::string said = (rw ? std::string("(accepted)") : rw.error().message) + "\n" +
                                 (r ? std::string("(accepted)") : r.error().message) + "\n";
        (void)!::write(out[1], said.data(), said.size());
        _exit(0);
    }
    ::close(out[1]);
    std::string said;
    char buf[1024];
    for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) said.append(buf, static_cast<std::size_t>(n));
    ::close(out[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
    const std::string rw = said.substr(0, said.find('\n')), r = said.substr(said.find('\n') + 1);
    EXPECT_NE(rw.find("/dev/hidraw3: permission denied; install the udev rule"), std::string::npos) << rw;
    EXPECT_EQ(r, "(accepted)\n");
}

TEST_F(HidrawUmockdev, HotplugUnplugAndReplug) {
    SteadyClock clock;
    DeviceHub hub(clock, DeviceHub::Mode::threaded);
    for (auto& d : hid_drivers()) hub.add_driver(std::move(d));
    HidrawSourceOptions o;
    o.wanted = [&](const DeviceDescriptor& d) { return hub.has_driver(d); };
    hub.add_source(HidrawSource::create(clock, o).value());
    DeviceProxy& pad = hub.proxy({"", "", "controller"});
    hub.update(clock.now());
    EXPECT_FALSE(pad.connected());

    // Plugged in while running: udev announces it.
    std::string sys =
        add_device(0, ds4_descriptor(), kSonyVendor, kDualShock4, {ds4_report(255, true, 0, 0)}, ds4_calibration());
    umockdev_testbed_uevent(testbed_, sys.c_str(), "add");
    ASSERT_TRUE(until(hub, clock, [&] { return pad.connected() && pad.button("cross"); }));
    EXPECT_EQ(pad.binds(), 1u);

    // Unplugged: the proxy keeps the last values, flagged disconnected.
    umockdev_testbed_uevent(testbed_, sys.c_str(), "remove");
    umockdev_testbed_remove_device(testbed_, sys.c_str());
    ASSERT_TRUE(until(hub, clock, [&] { return !pad.connected(); }));
    EXPECT_TRUE(pad.button("cross"));
    EXPECT_TRUE(hub.devices().empty());

    // Plugged back, as another node (as replugs often are; umockdev 0.17 also keeps the old
    // node's file): the same proxy rebinds, by role, and follows the new reports.
    sys = add_device(1, ds4_descriptor(), kSonyVendor, kDualShock4, {ds4_report(0, false, 0, 0)}, ds4_calibration());
    umockdev_testbed_uevent(testbed_, sys.c_str(), "add");
    ASSERT_TRUE(until(hub, clock, [&] { return pad.connected() && !pad.button("cross"); }));
    EXPECT_EQ(pad.binds(), 2u);
    EXPECT_EQ(pad.axis("left x"), -1.0);
}

}  // namespace
}  // namespace vergence::devices::hid
