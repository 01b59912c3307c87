#include "devices/usb/xbox360_driver.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace vergence::devices::usb {
namespace {

constexpr std::size_t kPacket = 32;  // xpad.c's XPAD_PKT_LEN
constexpr int kInFlight = 2;

struct ButtonBit {
    const char* name;
    int byte;  // 2 or 3
    std::uint8_t mask;
};

// xpad360_process_packet: byte 2 d-pad up, down, left, right, start, back, left and right
// stick; byte 3 LB, RB, guide, (unused), A, B, X, Y.
constexpr ButtonBit kButtons[] = {{"a", 3, 0x10},     {"b", 3, 0x20},  {"x", 3, 0x40},    {"y", 3, 0x80},
                                  {"lb", 3, 0x01},    {"rb", 3, 0x02}, {"back", 2, 0x20}, {"start", 2, 0x10},
                                  {"guide", 3, 0x04}, {"ls", 2, 0x40}, {"rs", 2, 0x80}};

// The standard gamepad controls (devices/gamepad.h): the pad SDL's naming was made from.
constexpr GamepadBinding kXboxGamepad[] = {
    {"a", "a"},
    {"b", "b"},
    {"x", "x"},
    {"y", "y"},
    {"back", "back"},
    {"guide", "guide"},
    {"start", "start"},
    {"leftstick", "ls"},
    {"rightstick", "rs"},
    {"leftshoulder", "lb"},
    {"rightshoulder", "rb"},
    {"dpup", "hat y", -1},
    {"dpdown", "hat y", 1},
    {"dpleft", "hat x", -1},
    {"dpright", "hat x", 1},
    {"leftx", "left x"},
    {"lefty", "left y"},
    {"rightx", "right x"},
    {"righty", "right y"},
    {"lefttrigger", "lt"},
    {"righttrigger", "rt"},
};

double stick(std::int16_t v) { return std::clamp(static_cast<double>(v) / 32767.0, -1.0, 1.0); }

class Xbox360Device final : public Device {
public:
    Xbox360Device(const DeviceDescriptor& d, std::unique_ptr<UsbTransport> t)
        : Device(d, "xbox360", make_channels()), transport_(std::move(t)) {
        set_gamepad(kXboxGamepad);
        for (const UsbEndpointInfo& e : transport_->info().endpoints) {
            if ((e.attributes & 3) != 3) continue;  // interrupt endpoints only
            if (e.address & 0x80) in_ = in_ ? in_ : e.address;
            else out_ = out_ ? out_ : e.address;
        }
        if (!in_) in_ = 0x81;  // the pad's own addresses, when the transport does not say
        if (!out_) out_ = 0x01;
    }

    static std::vector<ChannelInfo> make_channels() {
        std::vector<ChannelInfo> c = gamepad_channels("lt", "rt");
        for (const ButtonBit& b : kButtons) c.push_back({ChannelKind::button, b.name, "", 0, 1});
        return c;
    }

    Status start() {
        for (int i = 0; i < kInFlight; ++i)
            if (auto s = submit_in(); !s) return s;
        return send(xbox360_led(2));
    }

    std::vector<ChannelInfo> outputs() const override {
        return {{ChannelKind::axis, "rumble strong", "", 0, 1},
                {ChannelKind::axis, "rumble weak", "", 0, 1},
                {ChannelKind::axis, "led", "xpad LED command", 0, 15}};
    }

    Status set_output(std::string_view name, double value) override {
        const auto level = static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 1.0) * 255));
        if (name == "rumble strong") {
            strong_ = level;
            return send(xbox360_rumble(strong_, weak_));
        }
        if (name == "rumble weak") {
            weak_ = level;
            return send(xbox360_rumble(strong_, weak_));
        }
        if (name == "led") return send(xbox360_led(static_cast<std::uint8_t>(std::clamp(value, 0.0, 15.0))));
        return Device::set_output(name, value);
    }

    Result<bool> read_input(Duration timeout) override {
        auto c = transport_->next_completion(timeout);
        if (!c) return c.error();
        if (!*c) return false;
        const UsbCompletion& done = **c;
        const bool was_in = in_ids_.erase(done.id) > 0;
        if (done.status == UsbStatus::no_device) return Error{descriptor().path + ": the device is gone"};
        if (!was_in) return true;  // an OUT transfer finished
        if (done.status == UsbStatus::completed) {
            emit(raw_sample(0, done.completed, done.data));
            if (const auto in = parse_xbox360_report(done.data)) apply(*in, done.completed);
        } else if (done.status != UsbStatus::cancelled && ++errors_ > 100) {
            return Error{descriptor().path + ": the interrupt endpoint keeps failing (" +
                         std::string(usb_status_name(done.status)) + ")"};
        }
        if (done.status != UsbStatus::cancelled)
            if (auto s = submit_in(); !s) return s.error();
        return true;
    }

private:
    Status submit_in() {
        UsbTransfer t;
        t.type = UsbTransferType::interrupt;
        t.endpoint = in_;
        t.length = kPacket;
        auto id = transport_->submit(t);
        if (!id) return id.error();
        in_ids_.insert(*id);
        return {};
    }

    Status send(std::vector<std::uint8_t> packet) {
        UsbTransfer t;
        t.type = UsbTransferType::interrupt;
        t.endpoint = out_;
        t.data = std::move(packet);
        auto id = transport_->submit(t);
        if (!id) return id.error();
        return {};
    }

    void apply(const Xbox360Input& in, Time t) {
        std::uint16_t ch = 1;
        // Y sticks come positive up; the channels run positive down, as the HID pads'.
        emit_value(ch++, stick(in.lx), t);
        emit_value(ch++, -stick(in.ly), t);
        emit_value(ch++, stick(in.rx), t);
        emit_value(ch++, -stick(in.ry), t);
        emit_value(ch++, in.lt / 255.0, t);
        emit_value(ch++, in.rt / 255.0, t);
        const std::uint8_t d = in.buttons_lo;
        emit_value(ch++, ((d & 0x08) ? 1 : 0) - ((d & 0x04) ? 1 : 0), t);
        emit_value(ch++, ((d & 0x02) ? 1 : 0) - ((d & 0x01) ? 1 : 0), t);
        for (const ButtonBit& b : kButtons)
            emit_value(ch++, ((b.byte == 2 ? in.buttons_lo : in.buttons_hi) & b.mask) ? 1 : 0, t);
    }

    std::unique_ptr<UsbTransport> transport_;
    std::uint8_t in_ = 0, out_ = 0;
    std::set<std::uint64_t> in_ids_;
    std::uint8_t strong_ = 0, weak_ = 0;
    int errors_ = 0;
};

}  // namespace

std::optional<Xbox360Input> parse_xbox360_report(std::span<const std::uint8_t> b) {
    if (b.size() < 14 || b[0] != 0x00 || b[1] < 0x14) return std::nullopt;
    auto s16 = [&](std::size_t at) { return static_cast<std::int16_t>(b[at] | b[at + 1] << 8); };
    Xbox360Input in;
    in.buttons_lo = b[2];
    in.buttons_hi = b[3];
    in.lt = b[4];
    in.rt = b[5];
    in.lx = s16(6);
    in.ly = s16(8);
    in.rx = s16(10);
    in.ry = s16(12);
    return in;
}

std::vector<std::uint8_t> xbox360_rumble(std::uint8_t strong, std::uint8_t weak) {
    return {0x00, 0x08, 0x00, strong, weak, 0x00, 0x00, 0x00};
}

std::vector<std::uint8_t> xbox360_led(std::uint8_t command) {
    return {0x01, 0x03, static_cast<std::uint8_t>(command % 16)};
}

std::vector<ProbeKey> Xbox360Driver::probes() const {
    ProbeKey by_class;
    by_class.transport = TransportKind::usb;
    by_class.interface_class = 0xFF;
    by_class.interface_subclass = 0x5D;
    by_class.interface_protocol = 0x01;
    ProbeKey by_id = by_class;
    by_id.vendor = kMicrosoftVendor;
    by_id.product = kXbox360Controller;
    return {by_class, by_id};
}

Result<std::unique_ptr<Device>> Xbox360Driver::open(const DeviceDescriptor& d, Transport transport) {
    if (!transport.usb) return Error{"not a USB transport"};
    auto dev = std::make_unique<Xbox360Device>(d, std::move(transport.usb));
    if (auto s = dev->start(); !s) return s.error();
    return std::unique_ptr<Device>(std::move(dev));
}

}  // namespace vergence::devices::usb
