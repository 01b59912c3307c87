// A head tracker that reports its IMU the way the Oculus Rift DK2 (2833:0021) does, the
// pattern for IMU head trackers: vendor-defined input report 0x0B of 64 bytes at 500 Hz,
// each carrying up to two 1 kHz samples (docs/DEVICES.md has the layout, after OpenHMD's
// Rift packet decoder):
//   0      report ID 0x0B
//   1-2    last command ID            3      samples in this report (more: some were lost)
//   4-5    sample counter             6-7    temperature, 0.01 degC (signed)
//   8-11   timestamp of the newest sample, microseconds
//   12-27  sample 0: accelerometer, then gyroscope, 8 bytes each
//   28-43  sample 1 (the newer, when there are two)
//   44-49  magnetometer x, y, z (signed 16 bits, 1e-4 gauss)
//   50-63  LED frame and exposure counters (not used)
// Each 8-byte vector packs three signed 21-bit values most significant bit first (the last
// bit unused); the scale is 1e-4 m/s^2 and 1e-4 rad/s. The sensor's frame is the head's
// (x right, y up, z back). The driver keeps the tracker streaming with keep-alive feature
// report 0x11 and turns samples into "imu" and a 3-DOF pose "head" through a Mahony filter.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "devices/device.h"
#include "devices/device_identity.h"
#include "devices/imu_filter.h"

namespace vergence::devices::hid {

using devices::kOculusVendor;  // devices/device_identity.h
inline constexpr std::uint16_t kRiftDk2 = 0x0021;

struct TrackerSample {
    glm::dvec3 accel_mps2{0.0};
    glm::dvec3 gyro_radps{0.0};
};

struct TrackerReport {
    int samples_reported = 0;  // the report's count (can exceed two)
    std::vector<TrackerSample> samples;  // the ones it carries, oldest first (at most two)
    std::uint16_t counter = 0;
    double temperature_c = 0;
    std::uint32_t timestamp_us = 0;  // of the newest sample
    glm::dvec3 mag_ut{0.0};
};

// Three signed 21-bit values from 8 bytes, most significant bit first.
std::array<std::int32_t, 3> unpack_21bit(std::span<const std::uint8_t, 8> b);
std::optional<TrackerReport> parse_tracker_report(std::span<const std::uint8_t> report);
// The keep-alive feature report: ID 0x11, command ID 0, flags 0x0B, interval in ms.
std::vector<std::uint8_t> keep_alive_report(std::uint16_t interval_ms);

class Dk2Driver final : public Driver {
public:
    explicit Dk2Driver(MahonyGains g = {}) : gains_(g) {}
    std::string_view name() const override { return "rift-dk2"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport transport) override;

private:
    MahonyGains gains_;
};

}  // namespace vergence::devices::hid
