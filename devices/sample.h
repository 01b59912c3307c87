// What devices deliver: samples on channels. A device lists its channels once (kind, name,
// unit, range); each sample names its channel by index and carries its arrival time and,
// where the device has one, its own timestamp mapped onto the runtime timeline.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>

#include "base/time.h"
#include "devices/pose.h"

namespace vergence::devices {

enum class ChannelKind : std::uint8_t { pose, button, axis, imu, raw };
std::string_view channel_kind_name(ChannelKind k);

struct ChannelInfo {
    ChannelKind kind = ChannelKind::axis;
    std::string name;  // "x", "button 1", "head", "report"
    std::string unit;  // axes: "" for normalized values; imu: "m/s^2, rad/s, uT"
    double min = -1.0;  // axis range (the values a sample's `value` takes)
    double max = 1.0;
};

inline constexpr Time kNoDeviceTime = std::numeric_limits<Time>::min();

// Accelerometer, gyroscope and magnetometer in SI units; `valid` bits: 1 accel, 2 gyro, 4 mag.
struct ImuReading {
    glm::dvec3 accel_mps2{0.0};
    glm::dvec3 gyro_radps{0.0};
    glm::dvec3 mag_ut{0.0};
    std::uint8_t valid = 0;
};

// Transport frames up to this size travel on raw channels; longer ones are cut and flagged.
inline constexpr std::size_t kMaxRawBytes = 128;

struct RawFrame {
    std::uint16_t size = 0;
    bool truncated = false;
    std::array<std::uint8_t, kMaxRawBytes> bytes{};
};

struct Sample {
    Time arrival = 0;  // when the transport delivered it (runtime timeline)
    Time device_time = kNoDeviceTime;  // the device's own timestamp, mapped onto the timeline
    std::uint16_t channel = 0;  // index into the device's channel list
    ChannelKind kind = ChannelKind::axis;
    double value = 0;  // axis value, or 0/1 for a button
    Pose pose;  // pose channels
    ImuReading imu;  // imu channels
    RawFrame raw;  // raw channels
};

}  // namespace vergence::devices
