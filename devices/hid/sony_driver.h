// Sony DualShock 4 (USB 054c:05c4, 054c:09cc) and DualSense (054c:0ce6) over USB. Their
// main input report (ID 0x01, 64 bytes) is mostly vendor-defined in the report descriptor,
// so the layout comes from the Linux kernel's drivers/hid/hid-playstation.c (struct
// dualshock4_input_report_usb, struct dualsense_input_report) and so does the calibration of
// the motion sensors: feature report 0x02 (37 bytes) on the DualShock 4, 0x05 (41 bytes) on
// the DualSense, read once when the device is opened.
//
// Channels: "left x", "left y", "right x", "right y" (-1..1, y down as the device reports),
// "l2", "r2" (0..1), "hat x", "hat y", the buttons ("square", "cross", "circle", "triangle",
// "l1", "r1", "l2 button", "r2 button", "share" or "create", "options", "l3", "r3", "ps",
// "touchpad", and "mute" on the DualSense), two touch points ("touch 0" pressed, "touch 0 x"
// and "touch 0 y" in touchpad pixels, likewise "touch 1"), "battery" (percent), "imu"
// (calibrated accelerometer and gyroscope with the device's own timestamp on the timeline),
// "orientation" (a 3-DOF pose from the IMU through a Mahony filter) and the raw "report".
#pragma once

#include <array>
#include <optional>
#include <span>

#include <glm/vec3.hpp>

#include "devices/device.h"
#include "devices/imu_filter.h"

namespace vergence::devices::hid {

inline constexpr std::uint16_t kSonyVendor = 0x054c, kDualShock4 = 0x05c4, kDualShock4v2 = 0x09cc, kDualSense = 0x0ce6;

// Per axis, as hid-playstation.c keeps it: calibrated = numer * (raw - bias) / denom, in
// 1/1024 deg/s for the gyroscope and 1/8192 g for the accelerometer.
struct AxisCalibration {
    int bias = 0;
    int numer = 1;
    int denom = 1;
};
struct ImuCalibration {
    std::array<AxisCalibration, 3> gyro, accel;
};

// The kernel's fallback when a device's calibration is missing or broken (a zero
// denominator): full scale over the int16 range.
ImuCalibration default_imu_calibration();
// From feature report 0x02 of a USB DualShock 4 (byte 0 is the ID). Axes whose data is
// unusable keep the fallback; `bad_axes` counts them.
ImuCalibration dualshock4_calibration(std::span<const std::uint8_t> feature, int* bad_axes = nullptr);
// From feature report 0x05 of a DualSense.
ImuCalibration dualsense_calibration(std::span<const std::uint8_t> feature, int* bad_axes = nullptr);

// In SI units: rad/s and m/s^2, in the controller's frame (x right, y up out of its face, z
// toward the player; the kernel names the gyroscope axes pitch, yaw and roll).
glm::dvec3 calibrated_gyro(const ImuCalibration& c, const std::array<std::int16_t, 3>& raw);
glm::dvec3 calibrated_accel(const ImuCalibration& c, const std::array<std::int16_t, 3>& raw);

struct TouchPoint {
    bool active = false;
    int x = 0, y = 0;  // pixels: DualShock 4 1920 x 942, DualSense 1920 x 1080
};

enum SonyButton : std::uint32_t {
    kSquare = 1u << 0,
    kCross = 1u << 1,
    kCircle = 1u << 2,
    kTriangle = 1u << 3,
    kL1 = 1u << 4,
    kR1 = 1u << 5,
    kL2Button = 1u << 6,
    kR2Button = 1u << 7,
    kShare = 1u << 8,
    kOptions = 1u << 9,
    kL3 = 1u << 10,
    kR3 = 1u << 11,
    kPs = 1u << 12,
    kTouchpad = 1u << 13,
    kMute = 1u << 14,
};

// The main input report, decoded but not yet scaled.
struct SonyInput {
    std::array<std::uint8_t, 4> sticks{};  // left x, left y, right x, right y; 128 is centred
    std::uint8_t l2 = 0, r2 = 0;
    std::uint8_t hat = 8;  // 0 north, clockwise to 7; 8 and above centred
    std::uint32_t buttons = 0;  // SonyButton bits
    std::optional<std::array<TouchPoint, 2>> touch;  // absent when the report carries none
    std::array<std::int16_t, 3> gyro{}, accel{};
    std::uint32_t timestamp = 0;  // DualShock 4: 16 bits of 16/3 us; DualSense: 32 bits of 1/3 us
    int battery_percent = -1;  // -1 when unknown
};

std::optional<SonyInput> parse_dualshock4_usb(std::span<const std::uint8_t> report);
std::optional<SonyInput> parse_dualsense_usb(std::span<const std::uint8_t> report);

struct SonyOptions {
    MahonyGains gains;
    double dead_zone = 0.0;
};

class DualShock4Driver final : public Driver {
public:
    explicit DualShock4Driver(SonyOptions o = {}) : options_(o) {}
    std::string_view name() const override { return "sony-dualshock4"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) override;

private:
    SonyOptions options_;
};

class DualSenseDriver final : public Driver {
public:
    explicit DualSenseDriver(SonyOptions o = {}) : options_(o) {}
    std::string_view name() const override { return "sony-dualsense"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) override;

private:
    SonyOptions options_;
};

}  // namespace vergence::devices::hid
