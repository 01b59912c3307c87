// The HID drivers against reports built byte by byte: the generic driver on a flight stick,
// the 3D mouse driver with separate and combined reports, the DualShock 4 and DualSense
// layouts of drivers/hid/hid-playstation.c with their calibration, and the DK2-style tracker.
// Expected values are worked out here from the layouts and the kernel's formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>

#include "devices/hid/descriptor_file.h"
#include "devices/hid/dk2_driver.h"
#include "devices/hid/generic_driver.h"
#include "devices/hid/report_fields.h"
#include "devices/hid/sony_driver.h"
#include "sims/devices/simulated_hid.h"
#include "tests/support/process.h"
#include "tests/unit/devices/hid_bit_packing.h"

namespace vergence::devices::hid {
namespace {

std::vector<std::uint8_t> corpus_file(const std::string& name) {
    return read_descriptor_file(test::source_dir() + "/tests/data/hid/" + name).value();
}

constexpr double kG = 9.80665;
constexpr double kDegToRad = std::numbers::pi / 180.0;

// A device opened by a driver on a simulated transport that sends `reports` (`spacing` apart
// from t = spacing) and answers `features`; every sample it emits, read to the end.
struct DriverRun {
    std::unique_ptr<Device> device;
    std::vector<Sample> samples;
    std::map<std::string, Sample> last;  // by channel name
    std::vector<std::string> warnings;
    std::vector<std::vector<std::uint8_t>> sent;  // output and feature reports the driver sent
};

DriverRun run(Driver& driver, std::vector<std::uint8_t> descriptor, std::vector<std::vector<std::uint8_t>> reports,
              std::map<std::uint8_t, std::vector<std::uint8_t>> features = {}, std::uint16_t vendor = 0,
              std::uint16_t product = 0, Duration spacing = kNanosPerMilli) {
    VirtualClock clock(0);
    sims::SimulatedHidConfig cfg;
    cfg.info.path = "sim:test";
    cfg.info.vendor = vendor;
    cfg.info.product = product;
    cfg.descriptor = std::move(descriptor);
    for (std::size_t i = 0; i < reports.size(); ++i)
        cfg.raw_reports.push_back({static_cast<Time>(i + 1) * spacing, std::move(reports[i])});
    cfg.features = std::move(features);
    auto t = sims::SimulatedHidTransport::create(cfg, clock, 0);
    EXPECT_TRUE(t) << (t ? "" : t.error().message);
    sims::SimulatedHidTransport* sim = t->get();
    Transport tr;
    tr.hid = std::move(*t);
    DeviceDescriptor d;
    d.path = "sim:test";
    d.vendor = vendor;
    d.product = product;
    auto dev = driver.open(d, std::move(tr));
    EXPECT_TRUE(dev) << (dev ? "" : dev.error().message);
    DriverRun r;
    if (!dev) return r;
    r.device = std::move(*dev);
    clock.set(static_cast<Time>(cfg.raw_reports.size() + 1) * spacing);
    while (r.device->read_input(0).value()) {
        Sample s;
        while (r.device->ring().pop(s)) {
            r.samples.push_back(s);
            r.last[r.device->channels()[s.channel].name] = s;
        }
    }
    r.warnings = r.device->take_warnings();
    r.sent = sim->received();
    return r;
}

// ---- generic ----------------------------------------------------------------------------------

TEST(GenericHid, FlightStickAxesPedalsHatAndOneBitControls) {
    // flight_stick.hex: X bits 0-9, Y 10-19 (0..1023), rudder 20-27 and throttle 28-35
    // (0..255), hat 36-39 (0..7, null), buttons 40-47, Game 0x39 at 48, AC Home at 49.
    const Descriptor d = parse_report_descriptor(corpus_file("flight_stick.hex")).value();
    std::vector<std::vector<std::int64_t>> v = {{1023, 0}, {0, 255}, {2}, {0, 0, 1, 0, 0, 0, 0, 1}, {1}, {1}, {0}};
    std::vector<std::uint8_t> report = test::encode_report_independently(d.reports[0], v);
    GenericDriver drv;
    DriverRun r = run(drv, corpus_file("flight_stick.hex"), {report});
    ASSERT_TRUE(r.device);
    EXPECT_DOUBLE_EQ(r.last.at("x").value, 1.0);  // 1023 of 0..1023
    EXPECT_DOUBLE_EQ(r.last.at("y").value, -1.0);  // 0
    EXPECT_DOUBLE_EQ(r.last.at("rudder").value, -1.0);  // centred axis, 0 of 0..255
    EXPECT_DOUBLE_EQ(r.last.at("throttle").value, 1.0);  // one-sided, 255 of 0..255
    // Hat position 2 of 8 is east: x = 1, y = 0.
    EXPECT_DOUBLE_EQ(r.last.at("hat x").value, 1.0);
    EXPECT_DOUBLE_EQ(r.last.at("hat y").value, 0.0);
    EXPECT_EQ(r.last.at("button 3").value, 1);
    EXPECT_EQ(r.last.at("button 8").value, 1);
    EXPECT_EQ(r.last.at("button 1").value, 0);
    EXPECT_EQ(r.last.at("game 0x39").value, 1);
    EXPECT_EQ(r.last.at("ac home").value, 1);
    EXPECT_EQ(r.last.at("report").raw.size, 7);
}

TEST(GenericHid, ZeroWidthFieldsGiveNoChannel) {
    // zero_width.hex: X and Y 0..255, Z and button 5 of Report Size 0 (no bits: the device
    // never reports them), buttons 1-4 at bits 16-19. X 255, Y 0, buttons 2 and 4.
    GenericDriver drv;
    DriverRun r = run(drv, corpus_file("zero_width.hex"), {{0xff, 0x00, 0x0a, 0x00}});
    ASSERT_TRUE(r.device);
    EXPECT_DOUBLE_EQ(r.last.at("x").value, 1.0);
    EXPECT_DOUBLE_EQ(r.last.at("y").value, -1.0);
    EXPECT_EQ(r.last.at("button 2").value, 1);
    EXPECT_EQ(r.last.at("button 4").value, 1);
    EXPECT_EQ(r.last.at("button 1").value, 0);
    for (const ChannelInfo& c : r.device->channels()) {
        EXPECT_NE(c.name, "z");
        EXPECT_NE(c.name, "button 5");
    }
}

TEST(GenericHid, HatNorthIsUpAndTheNullStateCentres) {
    const Descriptor d = parse_report_descriptor(corpus_file("flight_stick.hex")).value();
    auto with_hat = [&](std::int64_t h) {
        return test::encode_report_independently(d.reports[0],
                                                 {{512, 512}, {128, 0}, {h}, {0, 0, 0, 0, 0, 0, 0, 0}, {0}, {0}, {0}});
    };
    GenericDriver drv;
    DriverRun north = run(drv, corpus_file("flight_stick.hex"), {with_hat(0)});
    EXPECT_DOUBLE_EQ(north.last.at("hat x").value, 0.0);
    EXPECT_DOUBLE_EQ(north.last.at("hat y").value, -1.0);  // evdev's convention: up is -1
    DriverRun sw = run(drv, corpus_file("flight_stick.hex"), {with_hat(5)});
    EXPECT_DOUBLE_EQ(sw.last.at("hat x").value, -1.0);
    EXPECT_DOUBLE_EQ(sw.last.at("hat y").value, 1.0);
    DriverRun null = run(drv, corpus_file("flight_stick.hex"), {with_hat(8)});  // 8: outside 0..7
    EXPECT_DOUBLE_EQ(null.last.at("hat x").value, 0.0);
    EXPECT_DOUBLE_EQ(null.last.at("hat y").value, 0.0);
    // X 512 of 0..1023: (512/1023)*2-1.
    EXPECT_NEAR(north.last.at("x").value, 2.0 * 512 / 1023 - 1, 1e-12);
}

TEST(GenericHid, DeadZone) {
    EXPECT_DOUBLE_EQ(normalize_axis(140, 0, 255, false, 0.1), 0.0);  // 0.098 is inside 0.1
    // 255 -> 1 stays 1; 0.5 -> (0.5 - 0.1) / 0.9.
    EXPECT_DOUBLE_EQ(normalize_axis(255, 0, 255, false, 0.1), 1.0);
    EXPECT_NEAR(normalize_axis(-50, -100, 100, false, 0.2), -(0.5 - 0.2) / 0.8, 1e-12);
    EXPECT_DOUBLE_EQ(normalize_axis(64, 0, 255, true, 0.5), 64.0 / 255);  // pedals have none
}

// ---- 3D mice ---------------------------------------------------------------------------------

// Little-endian 16-bit values after a report ID.
std::vector<std::uint8_t> report16(std::uint8_t id, std::initializer_list<int> values) {
    std::vector<std::uint8_t> r = {id};
    for (int v : values) {
        r.push_back(static_cast<std::uint8_t>(v & 0xFF));
        r.push_back(static_cast<std::uint8_t>((v >> 8) & 0xFF));
    }
    return r;
}

TEST(ThreeDMouse, SeparateTranslationAndRotationReportsMakeOneTwist) {
    // -350..350: 175 is 0.5, -350 is -1, 70 is 0.2. Tracking space from HID's axes:
    // (x, y, z) = (X, -Z, Y).
    MultiAxisDriver drv;
    DriverRun r = run(drv, corpus_file("3dmouse_separate.hex"),
                      {report16(1, {175, -350, 70}), report16(2, {0, 350, -175}), {3, 0x02, 0x00}});
    ASSERT_TRUE(r.device);
    EXPECT_EQ(r.device->driver(), "hid-3dmouse");
    const Pose& nav = r.last.at("navigation").pose;
    EXPECT_NEAR(nav.linear_velocity.x, 0.5, 1e-12);
    EXPECT_NEAR(nav.linear_velocity.y, -0.2, 1e-12);  // -Z
    EXPECT_NEAR(nav.linear_velocity.z, -1.0, 1e-12);  // Y
    EXPECT_NEAR(nav.angular_velocity.x, 0.0, 1e-12);
    EXPECT_NEAR(nav.angular_velocity.y, 0.5, 1e-12);  // -Rz
    EXPECT_NEAR(nav.angular_velocity.z, 1.0, 1e-12);  // Ry
    EXPECT_EQ(nav.validity, kLinearVelocityValid | kAngularVelocityValid);
    EXPECT_EQ(r.last.at("button 2").value, 1);
    // Two navigation samples: after report 1 (rotation still 0) and after report 2.
    int navs = 0;
    for (const Sample& s : r.samples) navs += r.device->channels()[s.channel].name == "navigation";
    EXPECT_EQ(navs, 2);
}

TEST(ThreeDMouse, AllSixAxesInOneReport) {
    MultiAxisDriver drv;
    DriverRun r = run(drv, corpus_file("3dmouse_combined.hex"), {report16(1, {-175, 0, 350, 35, -35, 0})});
    ASSERT_TRUE(r.device);
    const Pose& nav = r.last.at("navigation").pose;
    EXPECT_NEAR(nav.linear_velocity.x, -0.5, 1e-12);
    EXPECT_NEAR(nav.linear_velocity.y, -1.0, 1e-12);  // pushing down (Z = +1) moves down
    EXPECT_NEAR(nav.linear_velocity.z, 0.0, 1e-12);
    EXPECT_NEAR(nav.angular_velocity.x, 0.1, 1e-12);
    EXPECT_NEAR(nav.angular_velocity.y, 0.0, 1e-12);
    EXPECT_NEAR(nav.angular_velocity.z, -0.1, 1e-12);
}

// ---- Sony ---------------------------------------------------------------------------------------

void put16(std::vector<std::uint8_t>& b, std::size_t at, int v) {
    b[at] = static_cast<std::uint8_t>(v & 0xFF);
    b[at + 1] = static_cast<std::uint8_t>((v >> 8) & 0xFF);
}

// Feature report 0x02 of a USB DualShock 4 (hid-playstation.c): gyro biases at 1, 3, 5; plus
// and minus per axis at 7/9, 11/13, 15/17; speeds at 19, 21; accelerometer plus and minus
// per axis at 23/25, 27/29, 31/33.
std::vector<std::uint8_t> ds4_calibration_report() {
    std::vector<std::uint8_t> b(37, 0);
    b[0] = 0x02;
    put16(b, 1, 10);  // pitch bias (the kernel ignores gyro biases on the DS4)
    put16(b, 3, -5);
    put16(b, 5, 0);
    put16(b, 7, 8600);  // pitch plus
    put16(b, 9, -8580);  // pitch minus
    put16(b, 11, 8500);
    put16(b, 13, -8500);
    put16(b, 15, 8700);
    put16(b, 17, -8300);
    put16(b, 19, 540);  // speed plus
    put16(b, 21, 540);  // speed minus
    put16(b, 23, 8200);  // accel x plus
    put16(b, 25, -8000);  // accel x minus
    put16(b, 27, 8192);
    put16(b, 29, -8192);
    put16(b, 31, 8400);
    put16(b, 33, -7900);
    return b;
}

// A USB DualShock 4 input report (struct dualshock4_input_report_usb).
std::vector<std::uint8_t> ds4_report(std::uint16_t timestamp) {
    std::vector<std::uint8_t> b(64, 0);
    b[0] = 0x01;
    b[1] = 0;  // left x: full left
    b[2] = 255;  // left y: full down
    b[3] = 128;  // right x
    b[4] = 64;  // right y
    b[5] = 0x20 | 0x02;  // cross, hat 2 (east)
    b[6] = 0x01 | 0x10;  // L1, share
    b[7] = 0x01 | 0xFC;  // PS, plus the counter bits above
    b[8] = 255;  // L2 fully pressed
    b[9] = 51;  // R2 at 20 %
    put16(b, 10, timestamp);
    put16(b, 13, 1000);  // gyro pitch
    put16(b, 15, -2000);  // gyro yaw
    put16(b, 17, 0);  // gyro roll
    put16(b, 19, 100);  // accel x
    put16(b, 21, 8192);  // accel y: about 1 g up
    put16(b, 23, -300);  // accel z
    b[30] = 0x10 | 0x05;  // cable, battery level 5
    b[33] = 1;  // one touch report
    // Touch report 0 at 34: timestamp, point 0 active at (1000, 500), point 1 lifted.
    b[35] = 0x01;  // contact id 1, active
    b[36] = 1000 & 0xFF;
    b[37] = static_cast<std::uint8_t>((1000 >> 8) | (500 & 0x0F) << 4);
    b[38] = static_cast<std::uint8_t>(500 >> 4);
    b[39] = 0x82;  // inactive
    return b;
}

TEST(DualShock4, CalibrationFollowsTheKernel) {
    const ImuCalibration c = dualshock4_calibration(ds4_calibration_report());
    // Gyro: numer = (540 + 540) * 1024, denom = |plus - bias| + |minus - bias|, bias 0:
    // pitch |8600 - 10| + |-8580 - 10| = 17180.
    EXPECT_EQ(c.gyro[0].numer, 1080 * 1024);
    EXPECT_EQ(c.gyro[0].denom, 17180);
    EXPECT_EQ(c.gyro[0].bias, 0);
    EXPECT_EQ(c.gyro[1].denom, 8505 + 8495);
    EXPECT_EQ(c.gyro[2].denom, 17000);
    // Accel x: range_2g = 16200, bias = 8200 - 8100 = 100, numer 2 * 8192.
    EXPECT_EQ(c.accel[0].bias, 100);
    EXPECT_EQ(c.accel[0].denom, 16200);
    EXPECT_EQ(c.accel[0].numer, 16384);
    EXPECT_EQ(c.accel[2].bias, 8400 - 16300 / 2);
    // A calibration of zeros is unusable: every axis falls back to the nominal scale.
    int bad = 0;
    const ImuCalibration z = dualshock4_calibration(std::vector<std::uint8_t>(37, 0), &bad);
    EXPECT_EQ(bad, 6);
    EXPECT_EQ(z.gyro[0].numer, 2048 * 1024);
    EXPECT_EQ(z.gyro[0].denom, 32767);
    EXPECT_EQ(z.accel[1].numer, 4 * 8192);
}

TEST(DualShock4, ReportDecodesToSticksButtonsTriggersTouchAndImu) {
    DualShock4Driver drv;
    const auto cal = ds4_calibration_report();
    DriverRun r = run(drv, corpus_file("PS4ControllerUSB.rdesc.bin"), {ds4_report(1000), ds4_report(1375)},
                      {{0x02, cal}}, kSonyVendor, kDualShock4, 2 * kNanosPerMilli);
    ASSERT_TRUE(r.device);
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_DOUBLE_EQ(r.last.at("left x").value, -1.0);
    EXPECT_DOUBLE_EQ(r.last.at("left y").value, 1.0);
    EXPECT_DOUBLE_EQ(r.last.at("right x").value, 2.0 * 128 / 255 - 1);
    EXPECT_DOUBLE_EQ(r.last.at("right y").value, 2.0 * 64 / 255 - 1);
    EXPECT_DOUBLE_EQ(r.last.at("l2").value, 1.0);
    EXPECT_DOUBLE_EQ(r.last.at("r2").value, 0.2);
    EXPECT_DOUBLE_EQ(r.last.at("hat x").value, 1.0);
    EXPECT_DOUBLE_EQ(r.last.at("hat y").value, 0.0);
    EXPECT_EQ(r.last.at("cross").value, 1);
    EXPECT_EQ(r.last.at("square").value, 0);
    EXPECT_EQ(r.last.at("l1").value, 1);
    EXPECT_EQ(r.last.at("share").value, 1);
    EXPECT_EQ(r.last.at("ps").value, 1);
    EXPECT_EQ(r.last.at("touchpad").value, 0);  // the counter bits above are not buttons
    EXPECT_EQ(r.last.at("touch 0").value, 1);
    EXPECT_EQ(r.last.at("touch 0 x").value, 1000);
    EXPECT_EQ(r.last.at("touch 0 y").value, 500);
    EXPECT_EQ(r.last.at("touch 1").value, 0);
    EXPECT_EQ(r.last.count("touch 1 x"), 0u);  // a lifted finger's coordinates are not news
    EXPECT_EQ(r.last.at("battery").value, 55);  // level 5 on the cable: 5 * 10 + 5
    // IMU: gyro pitch 1000 counts -> 1080 * 1024 * 1000 / 17180 units of 1/1024 deg/s.
    const Sample& imu = r.last.at("imu");
    EXPECT_NEAR(imu.imu.gyro_radps.x, 1080.0 * 1000 / 17180 * kDegToRad, 1e-12);
    EXPECT_NEAR(imu.imu.gyro_radps.y, 1080.0 * -2000 / 17000 * kDegToRad, 1e-12);
    // Accel y: 16384 * (8192 - 0) / 16384 = 8192 units = 1 g; x: 16384 * (100 - 100) / 16200 = 0.
    EXPECT_NEAR(imu.imu.accel_mps2.y, kG, 1e-12);
    EXPECT_NEAR(imu.imu.accel_mps2.x, 0.0, 1e-12);
    EXPECT_EQ(imu.imu.valid, 3);
    // Device timestamps: 375 ticks of 16/3 us = 2000 us between the two reports.
    std::vector<Time> imu_times;
    for (const Sample& s : r.samples)
        if (s.kind == ChannelKind::imu) imu_times.push_back(s.device_time);
    ASSERT_EQ(imu_times.size(), 2u);
    EXPECT_EQ(imu_times[1] - imu_times[0], 2'000'000);
    // The orientation pose: tilt from the first accelerometer reading (nearly level).
    const Pose& o = r.last.at("orientation").pose;
    EXPECT_TRUE(o.validity & kOrientationValid);
    EXPECT_NEAR(o.angular_velocity.x, imu.imu.gyro_radps.x, 1e-12);
}

// The standard gamepad vocabulary as SDL lays out a DualShock 4: the face buttons by position
// (cross a, circle b, square x, triangle y), share back, options start, PS guide, every
// control of the vocabulary present.
TEST(DualShock4, PublishesEveryStandardGamepadControl) {
    DualShock4Driver drv;
    DriverRun r = run(drv, corpus_file("PS4ControllerUSB.rdesc.bin"), {ds4_report(1000)},
                      {{0x02, ds4_calibration_report()}}, kSonyVendor, kDualShock4, 2 * kNanosPerMilli);
    ASSERT_TRUE(r.device);
    const GamepadLayout& g = r.device->gamepad();
    const auto channel = [&](GamepadLayout::Source s) {
        return s.channel < 0 ? std::string("-") : r.device->channels()[static_cast<std::size_t>(s.channel)].name;
    };
    EXPECT_EQ(channel(g.button(GamepadButton::a)), "cross");
    EXPECT_EQ(channel(g.button(GamepadButton::b)), "circle");
    EXPECT_EQ(channel(g.button(GamepadButton::x)), "square");
    EXPECT_EQ(channel(g.button(GamepadButton::y)), "triangle");
    EXPECT_EQ(channel(g.button(GamepadButton::back)), "share");
    EXPECT_EQ(channel(g.button(GamepadButton::start)), "options");
    EXPECT_EQ(channel(g.button(GamepadButton::guide)), "ps");
    EXPECT_EQ(channel(g.button(GamepadButton::dpup)), "hat y");
    EXPECT_EQ(g.button(GamepadButton::dpup).sign, -1);  // north is y = -1 (hid-playstation)
    EXPECT_EQ(channel(g.axis(GamepadAxis::lefttrigger)), "l2");
    for (std::size_t i = 0; i < kGamepadButtons; ++i)
        EXPECT_GE(g.button(static_cast<GamepadButton>(i)).channel, 0) << gamepad_name(static_cast<GamepadButton>(i));
    for (std::size_t i = 0; i < kGamepadAxes; ++i)
        EXPECT_GE(g.axis(static_cast<GamepadAxis>(i)).channel, 0) << gamepad_name(static_cast<GamepadAxis>(i));
}

TEST(DualShock4, MissingCalibrationWarnsAndUsesTheNominalScale) {
    DualShock4Driver drv;
    // The simulated device answers feature 0x02 with its descriptor's blank report (ID then
    // zeros): every axis unusable.
    DriverRun r = run(drv, corpus_file("PS4ControllerUSB.rdesc.bin"), {ds4_report(0)}, {}, kSonyVendor, kDualShock4);
    ASSERT_TRUE(r.device);
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_NE(r.warnings[0].find("6 motion axes"), std::string::npos);
    // Nominal: 2048 * 1024 / 32767 units per count: 1000 counts -> 62.5 deg/s.
    EXPECT_NEAR(r.last.at("imu").imu.gyro_radps.x, 2048.0 * 1000 / 32767 * kDegToRad, 1e-12);
}

TEST(DualShock4, ABluetoothOneIsRefusedWithAReason) {
    VirtualClock clock(0);
    sims::SimulatedHidConfig cfg;
    cfg.info.bus = 5;
    cfg.descriptor = corpus_file("PS4ControllerBluetooth.rdesc.bin");
    Transport tr;
    tr.hid = std::move(sims::SimulatedHidTransport::create(cfg, clock, 0).value());
    auto dev = DualShock4Driver().open({}, std::move(tr));
    ASSERT_FALSE(dev);
    EXPECT_NE(dev.error().message.find("connect it by USB"), std::string::npos);
}

// struct dualsense_input_report after the ID byte.
std::vector<std::uint8_t> dualsense_report(std::uint32_t timestamp) {
    std::vector<std::uint8_t> b(64, 0);
    b[0] = 0x01;
    b[1] = 255;  // left x
    b[2] = 128;
    b[3] = 0;  // right x
    b[4] = 128;
    b[5] = 0;  // L2
    b[6] = 255;  // R2
    b[8] = 0x80 | 0x06;  // triangle, hat 6 (west)
    b[9] = 0x20 | 0x80;  // options, R3
    b[10] = 0x02 | 0x04;  // touchpad, mute
    put16(b, 16, -1024);  // gyro pitch
    put16(b, 18, 0);
    put16(b, 20, 2048);
    put16(b, 22, 0);
    put16(b, 24, 0);
    put16(b, 26, 8192);  // accel z: 1 g
    b[28] = static_cast<std::uint8_t>(timestamp);
    b[29] = static_cast<std::uint8_t>(timestamp >> 8);
    b[30] = static_cast<std::uint8_t>(timestamp >> 16);
    b[31] = static_cast<std::uint8_t>(timestamp >> 24);
    b[33] = 0x80;  // point 0 lifted
    b[37] = 0x05;  // point 1 at (1919, 1079)
    b[38] = 1919 & 0xFF;
    b[39] = static_cast<std::uint8_t>((1919 >> 8) | (1079 & 0x0F) << 4);
    b[40] = static_cast<std::uint8_t>(1079 >> 4);
    b[53] = 0x20 | 0x03;  // charging status 2 (full)
    return b;
}

TEST(DualSense, ReportDecodesWithItsCalibration) {
    // Feature 0x05: the DualSense keeps the gyro bias: calibrated = numer * (raw - bias) /
    // (plus - minus).
    std::vector<std::uint8_t> cal(41, 0);
    cal[0] = 0x05;
    put16(cal, 1, 24);  // pitch bias
    put16(cal, 7, 8192);  // pitch plus
    put16(cal, 9, -8192);  // pitch minus
    put16(cal, 11, 8000);
    put16(cal, 13, -8000);
    put16(cal, 15, 8192);
    put16(cal, 17, -8192);
    put16(cal, 19, 500);
    put16(cal, 21, 500);
    for (std::size_t i = 0; i < 3; ++i) {
        put16(cal, 23 + 4 * i, 8192);
        put16(cal, 25 + 4 * i, -8192);
    }
    DualSenseDriver drv;
    const std::uint32_t t0 = 0xFFFFF000u;  // the 32-bit counter wraps between the two reports
    DriverRun r =
        run(drv, corpus_file("PS5ControllerUSB.rdesc.bin"), {dualsense_report(t0), dualsense_report(t0 + 6000)},
            {{0x05, cal}}, kSonyVendor, kDualSense, 2 * kNanosPerMilli);
    ASSERT_TRUE(r.device);
    EXPECT_TRUE(r.warnings.empty());
    EXPECT_DOUBLE_EQ(r.last.at("left x").value, 1.0);
    EXPECT_DOUBLE_EQ(r.last.at("right x").value, -1.0);
    EXPECT_DOUBLE_EQ(r.last.at("l2").value, 0.0);
    EXPECT_DOUBLE_EQ(r.last.at("r2").value, 1.0);
    EXPECT_DOUBLE_EQ(r.last.at("hat x").value, -1.0);
    EXPECT_EQ(r.last.at("triangle").value, 1);
    EXPECT_EQ(r.last.at("options").value, 1);
    EXPECT_EQ(r.last.at("r3").value, 1);
    EXPECT_EQ(r.last.at("touchpad").value, 1);
    EXPECT_EQ(r.last.at("mute").value, 1);
    EXPECT_EQ(r.last.at("create").value, 0);
    EXPECT_EQ(r.last.at("touch 0").value, 0);
    EXPECT_EQ(r.last.at("touch 1").value, 1);
    EXPECT_EQ(r.last.at("touch 1 x").value, 1919);
    EXPECT_EQ(r.last.at("touch 1 y").value, 1079);
    EXPECT_EQ(r.last.at("battery").value, 100);
    // Pitch: 1000 * 1024 * (-1024 - 24) / 16384 units = -65.5 deg/s.
    const Sample& imu = r.last.at("imu");
    EXPECT_NEAR(imu.imu.gyro_radps.x, 1000.0 * (-1024 - 24) / 16384 * kDegToRad, 1e-12);
    EXPECT_NEAR(imu.imu.gyro_radps.z, 1000.0 * 2048 / 16384 * kDegToRad, 1e-12);
    // Accel: bias = 8192 - 16384 / 2 = 0; 2 * 8192 * 8192 / 16384 = 8192 units: 1 g.
    EXPECT_NEAR(imu.imu.accel_mps2.z, kG, 1e-12);
    // 6000 ticks of 1/3 us across the wrap: 2 ms.
    std::vector<Time> times;
    for (const Sample& s : r.samples)
        if (s.kind == ChannelKind::imu) times.push_back(s.device_time);
    ASSERT_EQ(times.size(), 2u);
    EXPECT_EQ(times[1] - times[0], 2'000'000);
}

TEST(Sony, ShortOrOtherReportsOnlyReachTheRawChannel) {
    DualShock4Driver drv;
    DriverRun r = run(drv, corpus_file("PS4ControllerUSB.rdesc.bin"), {{0x01, 0x80, 0x80}, {0x05, 0, 0}},
                      {{0x02, ds4_calibration_report()}}, kSonyVendor, kDualShock4);
    ASSERT_TRUE(r.device);
    for (const Sample& s : r.samples) EXPECT_EQ(s.kind, ChannelKind::raw);
    EXPECT_EQ(r.samples.size(), 2u);
}

// ---- DK2-style tracker ---------------------------------------------------------------------------

// Three signed 21-bit values packed most significant bit first into 8 bytes.
std::array<std::uint8_t, 8> pack21(std::int32_t a, std::int32_t b, std::int32_t c) {
    const std::uint64_t bits =
        (std::uint64_t(a) & 0x1FFFFF) << 43 | (std::uint64_t(b) & 0x1FFFFF) << 22 | (std::uint64_t(c) & 0x1FFFFF) << 1;
    std::array<std::uint8_t, 8> out{};
    for (int i = 0; i < 8; ++i) out[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(bits >> (56 - 8 * i));
    return out;
}

std::vector<std::uint8_t> dk2_report(std::uint8_t samples, std::uint32_t timestamp_us, std::int32_t gyro_z0,
                                     std::int32_t gyro_z1) {
    std::vector<std::uint8_t> b(64, 0);
    b[0] = 0x0B;
    b[3] = samples;
    put16(b, 4, 77);
    put16(b, 6, 2534);  // 25.34 degC
    b[8] = static_cast<std::uint8_t>(timestamp_us);
    b[9] = static_cast<std::uint8_t>(timestamp_us >> 8);
    b[10] = static_cast<std::uint8_t>(timestamp_us >> 16);
    b[11] = static_cast<std::uint8_t>(timestamp_us >> 24);
    const auto a = pack21(0, 98066, 0);  // 9.8066 m/s^2 up
    const auto g0 = pack21(-1, 1048575, gyro_z0), g1 = pack21(0, 0, gyro_z1);
    std::copy(a.begin(), a.end(), b.begin() + 12);
    std::copy(g0.begin(), g0.end(), b.begin() + 20);
    std::copy(a.begin(), a.end(), b.begin() + 28);
    std::copy(g1.begin(), g1.end(), b.begin() + 36);
    put16(b, 44, -5000);  // mag x: -0.5 gauss = -50 uT
    return b;
}

TEST(Dk2Tracker, UnpacksTwentyOneBitVectors) {
    const auto p = pack21(-1048576, 1048575, -3);
    const auto v = unpack_21bit(p);
    EXPECT_EQ(v[0], -1048576);
    EXPECT_EQ(v[1], 1048575);
    EXPECT_EQ(v[2], -3);
    // By hand: 0x80 00 00 ... is x = 0x100000 (the sign bit) = -1048576, y = z = 0.
    const std::array<std::uint8_t, 8> h = {0x80, 0, 0, 0, 0, 0, 0, 0};
    EXPECT_EQ(unpack_21bit(h)[0], -1048576);
    EXPECT_EQ(unpack_21bit(h)[1], 0);
}

TEST(Dk2Tracker, TwoSamplesPerReportOneMillisecondApart) {
    Dk2Driver drv;
    DriverRun r = run(drv, corpus_file("dk2_style.hex"), {dk2_report(2, 5000, 10000, 20000), dk2_report(5, 7000, 0, 1)},
                      {}, kOculusVendor, kRiftDk2, 2 * kNanosPerMilli);
    ASSERT_TRUE(r.device);
    std::vector<const Sample*> imu;
    for (const Sample& s : r.samples)
        if (s.kind == ChannelKind::imu) imu.push_back(&s);
    ASSERT_EQ(imu.size(), 4u);  // two per report, even when the report counted five
    EXPECT_EQ(imu[1]->device_time - imu[0]->device_time, 1'000'000);
    EXPECT_EQ(imu[3]->device_time - imu[1]->device_time, 2'000'000);  // 7000 us - 5000 us
    EXPECT_NEAR(imu[0]->imu.gyro_radps.z, 1.0, 1e-12);  // 10000 * 1e-4 rad/s
    EXPECT_NEAR(imu[1]->imu.gyro_radps.z, 2.0, 1e-12);
    EXPECT_NEAR(imu[0]->imu.gyro_radps.x, -1e-4, 1e-15);
    EXPECT_NEAR(imu[0]->imu.gyro_radps.y, 104.8575, 1e-9);
    EXPECT_NEAR(imu[0]->imu.accel_mps2.y, 9.8066, 1e-12);
    EXPECT_NEAR(imu[0]->imu.mag_ut.x, -50.0, 1e-9);
    EXPECT_DOUBLE_EQ(r.last.at("temperature").value, 25.34);
    EXPECT_TRUE(r.last.at("head").pose.validity & kOrientationValid);
    // The driver asked the tracker to keep streaming: feature 0x11, 10 s.
    ASSERT_FALSE(r.sent.empty());
    EXPECT_EQ(r.sent[0], keep_alive_report(10000));
    EXPECT_EQ(r.sent[0], (std::vector<std::uint8_t>{0x11, 0, 0, 0x0B, 0x10, 0x27}));
}

}  // namespace
}  // namespace vergence::devices::hid
