#include "devices/hid/dk2_driver.h"

#include <algorithm>

#include "devices/device_clock.h"
#include "devices/hid/hid_device.h"

namespace vergence::devices::hid {
namespace {

constexpr std::uint8_t kSensorReport = 0x0B, kKeepAlive = 0x11;
constexpr std::size_t kSensorReportSize = 64;
constexpr double kImuScale = 1e-4;  // m/s^2 and rad/s per count
constexpr double kMagScaleUt = 1e-4 * 100;  // 1e-4 gauss per count, 100 uT per gauss
constexpr std::uint16_t kKeepAliveMs = 10000;
constexpr Duration kKeepAliveEvery = 3 * kNanosPerSecond;
constexpr Duration kSamplePeriod = kNanosPerMilli;  // 1 kHz

std::int32_t sign21(std::uint32_t v) { return static_cast<std::int32_t>(v << 11) >> 11; }

class Dk2Device final : public HidDevice {
public:
    Dk2Device(const DeviceDescriptor& d, std::unique_ptr<HidTransport> t, MahonyGains g)
        : HidDevice(d, "rift-dk2",
                    {{ChannelKind::raw, "report", "", 0, 0},
                     {ChannelKind::imu, "imu", "m/s^2, rad/s, uT", 0, 0},
                     {ChannelKind::pose, "head", "", 0, 0},
                     {ChannelKind::axis, "temperature", "degC", -40, 85}},
                    std::move(t)),
          clock_(1000.0, 32), orientation_(g) {}

private:
    void keep_alive(Time now) {
        if (auto s = transport().set_feature(keep_alive_report(kKeepAliveMs)); !s)
            warn("keep-alive feature report failed: " + s.error().message);
        last_keep_alive_ = now;
    }

    void decode(std::span<const std::uint8_t> bytes, Time arrival) override {
        if (!last_keep_alive_ || arrival - *last_keep_alive_ > kKeepAliveEvery) keep_alive(arrival);
        const auto report = parse_tracker_report(bytes);
        if (!report) return;
        const Time newest = clock_.map(report->timestamp_us, arrival);
        const std::size_t n = report->samples.size();
        for (std::size_t i = 0; i < n; ++i) {
            const TrackerSample& ts = report->samples[i];
            ImuReading imu;
            imu.accel_mps2 = ts.accel_mps2;
            imu.gyro_radps = ts.gyro_radps;
            imu.mag_ut = report->mag_ut;
            imu.valid = 1 | 2 | 4;
            emit_imu(1, 2, imu, arrival, newest - static_cast<Duration>(n - 1 - i) * kSamplePeriod, orientation_);
        }
        if (report->temperature_c != last_temperature_) {
            last_temperature_ = report->temperature_c;
            Sample t;
            t.kind = ChannelKind::axis;
            t.channel = 3;
            t.arrival = arrival;
            t.value = report->temperature_c;
            emit(t);
        }
    }

    DeviceClock clock_;
    ImuOrientation orientation_;
    std::optional<Time> last_keep_alive_;
    double last_temperature_ = -1e9;
};

}  // namespace

std::array<std::int32_t, 3> unpack_21bit(std::span<const std::uint8_t, 8> b) {
    const std::uint32_t x = std::uint32_t{b[0]} << 13 | std::uint32_t{b[1]} << 5 | std::uint32_t{b[2]} >> 3;
    const std::uint32_t y = (std::uint32_t{b[2]} & 0x07) << 18 | std::uint32_t{b[3]} << 10 | std::uint32_t{b[4]} << 2 |
                            std::uint32_t{b[5]} >> 6;
    const std::uint32_t z = (std::uint32_t{b[5]} & 0x3F) << 15 | std::uint32_t{b[6]} << 7 | std::uint32_t{b[7]} >> 1;
    return {sign21(x), sign21(y), sign21(z)};
}

std::optional<TrackerReport> parse_tracker_report(std::span<const std::uint8_t> b) {
    if (b.size() < kSensorReportSize || b[0] != kSensorReport) return std::nullopt;
    TrackerReport r;
    r.samples_reported = b[3];
    r.counter = static_cast<std::uint16_t>(b[4] | b[5] << 8);
    r.temperature_c = static_cast<std::int16_t>(b[6] | b[7] << 8) * 0.01;
    r.timestamp_us = static_cast<std::uint32_t>(b[8] | b[9] << 8 | b[10] << 16) | std::uint32_t{b[11]} << 24;
    const int n = std::min(r.samples_reported, 2);
    for (int i = 0; i < n; ++i) {
        const std::size_t at = 12 + 16 * static_cast<std::size_t>(i);
        const auto a = unpack_21bit(std::span<const std::uint8_t, 8>(b.data() + at, 8));
        const auto g = unpack_21bit(std::span<const std::uint8_t, 8>(b.data() + at + 8, 8));
        r.samples.push_back({glm::dvec3(a[0], a[1], a[2]) * kImuScale, glm::dvec3(g[0], g[1], g[2]) * kImuScale});
    }
    for (int k = 0; k < 3; ++k)
        r.mag_ut[k] = static_cast<std::int16_t>(b[44 + 2 * k] | b[45 + 2 * k] << 8) * kMagScaleUt;
    return r;
}

std::vector<std::uint8_t> keep_alive_report(std::uint16_t interval_ms) {
    return {kKeepAlive,
            0x00,
            0x00,
            0x0B,
            static_cast<std::uint8_t>(interval_ms & 0xFF),
            static_cast<std::uint8_t>(interval_ms >> 8)};
}

std::vector<ProbeKey> Dk2Driver::probes() const {
    ProbeKey k;
    k.transport = TransportKind::hid;
    k.vendor = kOculusVendor;
    k.product = kRiftDk2;
    return {k};
}

Result<std::unique_ptr<Device>> Dk2Driver::open(const DeviceDescriptor& d, Transport transport) {
    if (!transport.hid) return Error{"not a HID transport"};
    auto device = std::make_unique<Dk2Device>(d, std::move(transport.hid), gains_);
    return std::unique_ptr<Device>(std::move(device));
}

}  // namespace vergence::devices::hid
