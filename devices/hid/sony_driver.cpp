#include "devices/hid/sony_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "devices/device_clock.h"
#include "devices/hid/generic_driver.h"
#include "devices/hid/hid_device.h"
#include "devices/hid/report_descriptor.h"

namespace vergence::devices::hid {
namespace {

// drivers/hid/hid-playstation.c
constexpr std::uint8_t kInputReport = 0x01;
constexpr std::size_t kInputSize = 64;
constexpr std::uint8_t kDs4Calibration = 0x02, kDsCalibration = 0x05;
constexpr std::size_t kDs4CalibrationSize = 37, kDsCalibrationSize = 41;
constexpr int kGyroResPerDegS = 1024, kAccResPerG = 8192;
constexpr int kGyroRange = 2048 * kGyroResPerDegS, kAccRange = 4 * kAccResPerG;
constexpr int kS16Max = 32767;
constexpr double kStandardGravity = 9.80665;  // m/s^2 per g

int le16s(std::span<const std::uint8_t> b, std::size_t at) { return static_cast<std::int16_t>(b[at] | b[at + 1] << 8); }

void sanitize(ImuCalibration& c, int* bad) {
    int n = 0;
    for (auto& g : c.gyro)
        if (g.denom == 0) {
            g = {0, kGyroRange, kS16Max};
            ++n;
        }
    for (auto& a : c.accel)
        if (a.denom == 0) {
            a = {0, kAccRange, kS16Max};
            ++n;
        }
    if (bad) *bad = n;
}

// Touch point bytes: contact (bit 7 set: no finger), x low 8 bits, x high 4 | y low 4, y high 8.
TouchPoint touch_point(std::span<const std::uint8_t> b, std::size_t at) {
    TouchPoint p;
    p.active = !(b[at] & 0x80);
    p.x = b[at + 1] | (b[at + 2] & 0x0F) << 8;
    p.y = (b[at + 2] >> 4) | b[at + 3] << 4;
    return p;
}

// buttons[0..2] as both controllers lay them out: hat and face buttons, shoulder and stick
// buttons, then PS, touchpad and (DualSense) mute.
void buttons_from(SonyInput& in, std::uint8_t b0, std::uint8_t b1, std::uint8_t b2) {
    in.hat = b0 & 0x0F;
    std::uint32_t m = (b0 >> 4) & 0x0F;  // square, cross, circle, triangle
    m |= std::uint32_t{b1} << 4;  // l1, r1, l2, r2, share/create, options, l3, r3
    m |= std::uint32_t{b2 & 0x07u} << 12;  // ps, touchpad, mute
    in.buttons = m;
}

std::int16_t s16(std::span<const std::uint8_t> b, std::size_t at) { return static_cast<std::int16_t>(le16s(b, at)); }

// ---- the device ------------------------------------------------------------------------------

enum class Model { dualshock4, dualsense };

struct ButtonChannel {
    SonyButton bit;
    const char* name;
};

// The standard gamepad controls (devices/gamepad.h) of both pads, as SDL's mapping lays them out:
// the face buttons by position (cross is a, circle b, square x, triangle y).
constexpr GamepadBinding kSonyGamepad[] = {
    {"a", "cross"},        {"b", "circle"},        {"x", "square"},         {"y", "triangle"},
    {"back", "share"},     {"back", "create"},     {"guide", "ps"},         {"start", "options"},
    {"leftstick", "l3"},   {"rightstick", "r3"},   {"leftshoulder", "l1"},  {"rightshoulder", "r1"},
    {"dpup", "hat y", -1}, {"dpdown", "hat y", 1}, {"dpleft", "hat x", -1}, {"dpright", "hat x", 1},
    {"leftx", "left x"},   {"lefty", "left y"},    {"rightx", "right x"},   {"righty", "right y"},
    {"lefttrigger", "l2"}, {"righttrigger", "r2"},
};

class SonyDevice final : public HidDevice {
public:
    SonyDevice(const DeviceDescriptor& d, Model model, std::unique_ptr<HidTransport> t, ImuCalibration cal,
               SonyOptions o)
        : HidDevice(d, model == Model::dualshock4 ? "sony-dualshock4" : "sony-dualsense", make_channels(model),
                    std::move(t)),
          model_(model), cal_(cal), options_(o),
          clock_(model == Model::dualshock4 ? 16000.0 / 3.0 : 1000.0 / 3.0, model == Model::dualshock4 ? 16 : 32),
          orientation_(o.gains) {
        set_gamepad(kSonyGamepad);
    }

    static std::vector<ChannelInfo> make_channels(Model model) {
        std::vector<ChannelInfo> c = gamepad_channels("l2", "r2");
        for (const ButtonChannel& b : buttons(model)) c.push_back({ChannelKind::button, b.name, "", 0, 1});
        const double h = model == Model::dualshock4 ? 941 : 1079;
        for (const char* n : {"touch 0", "touch 1"}) {
            c.push_back({ChannelKind::button, n, "", 0, 1});
            c.push_back({ChannelKind::axis, std::string(n) + " x", "px", 0, 1919});
            c.push_back({ChannelKind::axis, std::string(n) + " y", "px", 0, h});
        }
        c.push_back({ChannelKind::axis, "battery", "%", 0, 100});
        c.push_back({ChannelKind::imu, "imu", "m/s^2, rad/s", 0, 0});
        c.push_back({ChannelKind::pose, "orientation", "", 0, 0});
        return c;
    }

    static std::vector<ButtonChannel> buttons(Model model) {
        std::vector<ButtonChannel> b = {{kSquare, "square"},
                                        {kCross, "cross"},
                                        {kCircle, "circle"},
                                        {kTriangle, "triangle"},
                                        {kL1, "l1"},
                                        {kR1, "r1"},
                                        {kL2Button, "l2 button"},
                                        {kR2Button, "r2 button"},
                                        {kShare, model == Model::dualshock4 ? "share" : "create"},
                                        {kOptions, "options"},
                                        {kL3, "l3"},
                                        {kR3, "r3"},
                                        {kPs, "ps"},
                                        {kTouchpad, "touchpad"}};
        if (model == Model::dualsense) b.push_back({kMute, "mute"});
        return b;
    }

private:
    void decode(std::span<const std::uint8_t> report, Time arrival) override {
        const auto in = model_ == Model::dualshock4 ? parse_dualshock4_usb(report) : parse_dualsense_usb(report);
        if (!in) return;  // another report (or a short one): only the raw channel has it
        apply(*in, arrival);
    }

    void apply(const SonyInput& in, Time arrival) {
        std::uint16_t ch = 1;
        for (std::uint8_t v : in.sticks)
            emit_value(ch++, normalize_axis(v, 0, 255, false, options_.dead_zone), arrival);
        emit_value(ch++, in.l2 / 255.0, arrival);
        emit_value(ch++, in.r2 / 255.0, arrival);
        // hid-playstation.c's ps_gamepad_hat_mapping: north is y = -1, clockwise.
        static constexpr int kHatX[] = {0, 1, 1, 1, 0, -1, -1, -1, 0}, kHatY[] = {-1, -1, 0, 1, 1, 1, 0, -1, 0};
        const int hat = in.hat < 8 ? in.hat : 8;
        emit_value(ch++, kHatX[hat], arrival);
        emit_value(ch++, kHatY[hat], arrival);
        for (const ButtonChannel& b : buttons(model_)) emit_value(ch++, (in.buttons & b.bit) ? 1 : 0, arrival);
        for (std::size_t i = 0; i < 2; ++i, ch += 3) {
            if (!in.touch) continue;
            const TouchPoint& p = (*in.touch)[i];
            emit_value(ch, p.active ? 1 : 0, arrival);
            if (!p.active) continue;  // the coordinates of a lifted finger are stale
            emit_value(static_cast<std::uint16_t>(ch + 1), p.x, arrival);
            emit_value(static_cast<std::uint16_t>(ch + 2), p.y, arrival);
        }
        if (in.battery_percent >= 0) emit_value(ch, in.battery_percent, arrival);
        ++ch;

        ImuReading imu;
        imu.gyro_radps = calibrated_gyro(cal_, in.gyro);
        imu.accel_mps2 = calibrated_accel(cal_, in.accel);
        imu.valid = 1 | 2;
        emit_imu(ch, static_cast<std::uint16_t>(ch + 1), imu, arrival, clock_.map(in.timestamp, arrival), orientation_);
    }

    Model model_;
    ImuCalibration cal_;
    SonyOptions options_;
    DeviceClock clock_;
    ImuOrientation orientation_;
};

// The USB layout both share: gyroscope biases (pitch, yaw, roll), then per axis plus and
// minus readings, then the speeds those were taken at, then the accelerometer's plus and
// minus readings at +-1 g. The kernel applies no gyroscope bias on the DualShock 4 and
// divides by the bias-relative span there; the DualSense subtracts the bias and divides by
// plus - minus.
ImuCalibration sony_calibration(std::span<const std::uint8_t> b, std::size_t size, Model model, int* bad) {
    ImuCalibration c;
    if (b.size() < size) {
        c = default_imu_calibration();
        if (bad) *bad = 6;
        return c;
    }
    const int speed_2x = le16s(b, 19) + le16s(b, 21);
    for (std::size_t i = 0; i < 3; ++i) {
        const int bias = le16s(b, 1 + 2 * i), plus = le16s(b, 7 + 4 * i), minus = le16s(b, 9 + 4 * i);
        c.gyro[i] = model == Model::dualshock4
                        ? AxisCalibration{0, speed_2x * kGyroResPerDegS, std::abs(plus - bias) + std::abs(minus - bias)}
                        : AxisCalibration{bias, speed_2x * kGyroResPerDegS, plus - minus};
    }
    for (std::size_t i = 0; i < 3; ++i) {
        const int plus = le16s(b, 23 + 4 * i), minus = le16s(b, 25 + 4 * i);
        const int range_2g = plus - minus;
        c.accel[i] = {plus - range_2g / 2, 2 * kAccResPerG, range_2g};
    }
    sanitize(c, bad);
    return c;
}

Result<std::unique_ptr<Device>> open_sony(const DeviceDescriptor& d, Transport transport, Model model, SonyOptions o) {
    const char* what = model == Model::dualshock4 ? "DualShock 4" : "DualSense";
    if (!transport.hid) return Error{"not a HID transport"};
    HidTransport& t = *transport.hid;
    if (t.info().bus == 5)
        return Error{std::string("a ") + what + " over Bluetooth sends other reports; connect it by USB"};
    auto bytes = t.report_descriptor();
    if (!bytes) return Error{"cannot read the report descriptor: " + bytes.error().message};
    auto desc = parse_report_descriptor(*bytes);
    if (!desc) return Error{"report descriptor: " + desc.error().message};
    const Report* main = desc->find(ReportType::input, kInputReport);
    if (!main || main->size_bits != kInputSize * 8)
        return Error{std::string("the report descriptor has no 64-byte input report 1: not a USB ") + what};

    const std::uint8_t id = model == Model::dualshock4 ? kDs4Calibration : kDsCalibration;
    const std::size_t size = model == Model::dualshock4 ? kDs4CalibrationSize : kDsCalibrationSize;
    ImuCalibration cal = default_imu_calibration();
    std::string problem;
    auto feature = t.get_feature(id, size);
    if (!feature) problem = feature.error().message;
    else if (feature->size() < size || (*feature)[0] != id)
        problem =
            "feature report " + std::to_string(id) + " came back with " + std::to_string(feature->size()) + " bytes";
    int bad = 0;
    if (problem.empty())
        cal =
            model == Model::dualshock4 ? dualshock4_calibration(*feature, &bad) : dualsense_calibration(*feature, &bad);
    auto device = std::make_unique<SonyDevice>(d, model, std::move(transport.hid), cal, o);
    if (!problem.empty())
        device->warn(std::string(what) + ": no motion calibration (" + problem +
                     "); gyroscope and accelerometer use the nominal scale");
    else if (bad)
        device->warn(std::string(what) + ": " + std::to_string(bad) +
                     " motion axes have unusable calibration data; they use the nominal scale");
    return std::unique_ptr<Device>(std::move(device));
}

ProbeKey sony_key(std::uint16_t product) {
    ProbeKey k;
    k.transport = TransportKind::hid;
    k.vendor = kSonyVendor;
    k.product = product;
    return k;
}

}  // namespace

ImuCalibration default_imu_calibration() {
    ImuCalibration c;
    for (auto& g : c.gyro) g = {0, 0, 0};
    for (auto& a : c.accel) a = {0, 0, 0};
    sanitize(c, nullptr);
    return c;
}

ImuCalibration dualshock4_calibration(std::span<const std::uint8_t> b, int* bad) {
    return sony_calibration(b, kDs4CalibrationSize, Model::dualshock4, bad);
}

ImuCalibration dualsense_calibration(std::span<const std::uint8_t> b, int* bad) {
    return sony_calibration(b, kDsCalibrationSize, Model::dualsense, bad);
}

glm::dvec3 calibrated_gyro(const ImuCalibration& c, const std::array<std::int16_t, 3>& raw) {
    glm::dvec3 out;
    for (int i = 0; i < 3; ++i) {
        const AxisCalibration& a = c.gyro[static_cast<std::size_t>(i)];
        const double units = static_cast<double>(a.numer) * (raw[static_cast<std::size_t>(i)] - a.bias) / a.denom;
        out[i] = units / kGyroResPerDegS * std::numbers::pi / 180.0;
    }
    return out;
}

glm::dvec3 calibrated_accel(const ImuCalibration& c, const std::array<std::int16_t, 3>& raw) {
    glm::dvec3 out;
    for (int i = 0; i < 3; ++i) {
        const AxisCalibration& a = c.accel[static_cast<std::size_t>(i)];
        const double units = static_cast<double>(a.numer) * (raw[static_cast<std::size_t>(i)] - a.bias) / a.denom;
        out[i] = units / kAccResPerG * kStandardGravity;
    }
    return out;
}

std::optional<SonyInput> parse_dualshock4_usb(std::span<const std::uint8_t> b) {
    // struct dualshock4_input_report_usb: ID, then the common part (sticks, buttons[3],
    // triggers, sensor timestamp and temperature, gyro[3], accel[3], reserved[5], status[2],
    // reserved), then the touch reports.
    if (b.size() < kInputSize || b[0] != kInputReport) return std::nullopt;
    SonyInput in;
    in.sticks = {b[1], b[2], b[3], b[4]};
    buttons_from(in, b[5], b[6], b[7]);
    in.buttons &= ~std::uint32_t{kMute};  // the DualShock 4's bit 2 there is a counter bit
    in.l2 = b[8];
    in.r2 = b[9];
    in.timestamp = static_cast<std::uint32_t>(b[10] | b[11] << 8);
    for (std::size_t i = 0; i < 3; ++i) {
        in.gyro[i] = s16(b, 13 + 2 * i);
        in.accel[i] = s16(b, 19 + 2 * i);
    }
    const std::uint8_t status0 = b[30];
    const int level = status0 & 0x0F;
    if (status0 & 0x10) {  // cable: 0-10 in tens, 11 full, others errors
        in.battery_percent = level < 10 ? level * 10 + 5 : (level <= 11 ? 100 : -1);
    } else {
        in.battery_percent = level < 10 ? level * 10 + 5 : 100;
    }
    // Up to three touch reports of 9 bytes from byte 34; the last one is the newest.
    const int n = std::min<int>(b[33], 3);
    if (n > 0) {
        const std::size_t at = 34 + 9 * static_cast<std::size_t>(n - 1) + 1;  // past its timestamp byte
        in.touch = std::array<TouchPoint, 2>{touch_point(b, at), touch_point(b, at + 4)};
    }
    return in;
}

std::optional<SonyInput> parse_dualsense_usb(std::span<const std::uint8_t> b) {
    // struct dualsense_input_report after the ID: sticks, triggers, sequence, buttons[4],
    // reserved[4], gyro[3], accel[3], sensor timestamp (32 bits), reserved, two touch
    // points, reserved[12], status[3], reserved[8].
    if (b.size() < kInputSize || b[0] != kInputReport) return std::nullopt;
    SonyInput in;
    in.sticks = {b[1], b[2], b[3], b[4]};
    in.l2 = b[5];
    in.r2 = b[6];
    buttons_from(in, b[8], b[9], b[10]);
    for (std::size_t i = 0; i < 3; ++i) {
        in.gyro[i] = s16(b, 16 + 2 * i);
        in.accel[i] = s16(b, 22 + 2 * i);
    }
    in.timestamp = static_cast<std::uint32_t>(b[28] | b[29] << 8 | b[30] << 16) | std::uint32_t{b[31]} << 24;
    in.touch = std::array<TouchPoint, 2>{touch_point(b, 33), touch_point(b, 37)};
    const int level = b[53] & 0x0F, charging = b[53] >> 4;
    switch (charging) {
        case 0x0:
        case 0x1: in.battery_percent = std::min(level * 10 + 5, 100); break;
        case 0x2: in.battery_percent = 100; break;
        default: in.battery_percent = -1; break;  // errors: unknown
    }
    return in;
}

std::vector<ProbeKey> DualShock4Driver::probes() const { return {sony_key(kDualShock4), sony_key(kDualShock4v2)}; }

Result<std::unique_ptr<Device>> DualShock4Driver::open(const DeviceDescriptor& d, Transport transport) {
    return open_sony(d, std::move(transport), Model::dualshock4, options_);
}

std::vector<ProbeKey> DualSenseDriver::probes() const { return {sony_key(kDualSense)}; }

Result<std::unique_ptr<Device>> DualSenseDriver::open(const DeviceDescriptor& d, Transport transport) {
    return open_sony(d, std::move(transport), Model::dualsense, options_);
}

}  // namespace vergence::devices::hid
