#include "devices/hid/generic_driver.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "devices/hid/hid_device.h"
#include "devices/hid/report_decoder.h"
#include "devices/hid/report_descriptor.h"
#include "devices/hid/report_fields.h"
#include "devices/hid/usages.h"

namespace vergence::devices::hid {
namespace {

enum class Kind { axis, one_sided_axis, relative_axis, button, array_button, hat };

struct Mapping {
    std::uint8_t report_id = 0;
    std::size_t field = 0;  // index into the report's fields
    std::uint32_t element = 0;  // variable fields: which element
    std::uint32_t usage = 0;  // array buttons: the usage that means pressed
    Kind kind = Kind::axis;
    std::uint16_t channel = 0;  // hats: the x channel, y follows
    int nav_axis = -1;  // multi-axis controllers: 0..5 for X, Y, Z, Rx, Ry, Rz
    std::uint32_t value = 0;  // resolved: index of the element's value in the decoded report
};

bool one_sided(std::uint32_t u) { return u == kAccelerator || u == kBrake || u == kClutch || u == kThrottle; }

bool is_button_usage(std::uint32_t u, const Field& f) {
    const std::uint16_t page = static_cast<std::uint16_t>(u >> 16);
    if (page == kPageButton) return (u & 0xFFFF) != 0;
    // One-bit Game Controls and Consumer controls are on/off controls (HUT 1.3: OOC, MC).
    return (page == kPageGame || page == kPageConsumer) && f.size == 1 && f.logical_min == 0 && f.logical_max == 1;
}

int nav_axis_of(std::uint32_t u) {
    static constexpr std::array<std::uint32_t, 6> kAxes = {kX, kY, kZ, kRx, kRy, kRz};
    for (int i = 0; i < 6; ++i)
        if (kAxes[static_cast<std::size_t>(i)] == u) return i;
    return -1;
}

struct Plan {
    std::vector<ChannelInfo> channels = {{ChannelKind::raw, "report", "", 0, 0}};
    std::vector<Mapping> maps;
    int navigation = -1;  // channel index of the navigation pose, multi-axis controllers only
};

// Channels and mappings, in descriptor order.
Plan plan(const Descriptor& desc, bool multi_axis) {
    Plan p;
    auto add_channel = [&](ChannelInfo c) {
        for (std::size_t i = 0; i < p.channels.size(); ++i)
            if (p.channels[i].name == c.name) return static_cast<std::uint16_t>(i);
        p.channels.push_back(std::move(c));
        return static_cast<std::uint16_t>(p.channels.size() - 1);
    };
    for (const Report& r : desc.reports) {
        if (r.type != ReportType::input) continue;
        for (std::size_t fi = 0; fi < r.fields.size(); ++fi) {
            const Field& f = r.fields[fi];
            if (f.constant() || f.size == 0) continue;  // a field of Report Size 0 carries nothing
            if (!f.variable()) {
                // An array of usages: each button-like usage it can select is a button.
                if (f.usages.size() > 256) continue;  // keyboards and the like: not controller buttons
                for (std::uint32_t u : f.usages) {
                    const std::uint16_t page = static_cast<std::uint16_t>(u >> 16);
                    if (!(u & 0xFFFF) || (page != kPageButton && page != kPageGame && page != kPageConsumer)) continue;
                    p.maps.push_back({r.id, fi, 0, u, Kind::array_button,
                                      add_channel({ChannelKind::button, channel_name(u), "", 0, 1}), -1, 0});
                }
                continue;
            }
            for (std::uint32_t e = 0; e < f.count && e < f.usages.size(); ++e) {
                const std::uint32_t u = f.usages[e];
                Mapping m{r.id, fi, e, u, Kind::axis, 0, -1, 0};
                if (u == kHat) {
                    m.kind = Kind::hat;
                    m.channel = add_channel({ChannelKind::axis, "hat x", "", -1, 1});
                    add_channel({ChannelKind::axis, "hat y", "", -1, 1});
                } else if (is_button_usage(u, f)) {
                    m.kind = Kind::button;
                    m.channel = add_channel({ChannelKind::button, channel_name(u), "", 0, 1});
                } else {
                    const std::string name = channel_name(u);
                    if (name.empty()) continue;
                    if (multi_axis && nav_axis_of(u) >= 0) {
                        // 3D mice mark their axes relative, yet report the puck's displacement
                        // from rest: normalized like absolute axes.
                        m.nav_axis = nav_axis_of(u);
                        m.channel = add_channel({ChannelKind::axis, name, "", -1, 1});
                    } else if (f.flags & kRelative) {
                        m.kind = Kind::relative_axis;
                        m.channel = add_channel({ChannelKind::axis, name, "counts", static_cast<double>(f.logical_min),
                                                 static_cast<double>(f.logical_max)});
                    } else if (one_sided(u)) {
                        m.kind = Kind::one_sided_axis;
                        m.channel = add_channel({ChannelKind::axis, name, "", 0, 1});
                    } else {
                        m.channel = add_channel({ChannelKind::axis, name, "", -1, 1});
                    }
                }
                p.maps.push_back(m);
            }
        }
    }
    if (multi_axis) p.navigation = add_channel({ChannelKind::pose, "navigation", "twist, -1..1", -1, 1});
    return p;
}

class GenericDevice final : public HidDevice {
public:
    GenericDevice(const DeviceDescriptor& d, std::string driver, std::unique_ptr<HidTransport> t,
                  std::unique_ptr<Descriptor> desc, Plan p, GenericOptions o)
        : HidDevice(d, std::move(driver), std::move(p.channels), std::move(t)), desc_(std::move(desc)),
          decoder_(*desc_, ReportType::input), values_(decoder_.max_values()), options_(o), navigation_(p.navigation) {
        for (Mapping& m : p.maps) {
            const ReportDecoder::CompiledReport* r = decoder_.find(m.report_id);
            m.value = r->fields[m.field].first + m.element;
            by_report_[m.report_id].push_back(m);
        }
        // The standard gamepad controls by button number and axis name (devices/gamepad.h). A
        // multi-axis controller (a 3D mouse) publishes the same table: its axes are its
        // navigation pose too, and its buttons count from 1.
        set_gamepad(numbered_gamepad_table());
    }

private:
    void decode(std::span<const std::uint8_t> data, Time arrival) override {
        const ReportDecoder::CompiledReport* report = decoder_.decode(data, values_);
        if (!report) return;  // an ID the descriptor lacks: only the raw channel has it
        bool nav = false;
        for (const Mapping& m : by_report_[report->report->id]) {
            const Field& f = *report->fields[m.field].field;
            const std::int64_t v = values_[m.value];
            switch (m.kind) {
                case Kind::axis:
                case Kind::one_sided_axis: {
                    const double a = normalize_axis(v, f.logical_min, f.logical_max, m.kind == Kind::one_sided_axis,
                                                    options_.dead_zone);
                    emit_value(m.channel, a, arrival);
                    if (m.nav_axis >= 0) {
                        twist_[static_cast<std::size_t>(m.nav_axis)] = a;
                        nav = true;
                    }
                    break;
                }
                case Kind::relative_axis: emit_value(m.channel, static_cast<double>(v), arrival, true); break;
                case Kind::button: emit_value(m.channel, v != 0 ? 1 : 0, arrival); break;
                case Kind::array_button: {
                    bool on = false;
                    for (std::uint32_t i = 0; i < f.count; ++i) on |= array_usage(f, values_[m.value + i]) == m.usage;
                    emit_value(m.channel, on ? 1 : 0, arrival);
                    break;
                }
                case Kind::hat: {
                    // Positions lmin..lmax go round clockwise from north; outside: centred.
                    double x = 0, y = 0;
                    if (v >= f.logical_min && v <= f.logical_max) {
                        const double a = 2 * std::numbers::pi * static_cast<double>(v - f.logical_min) /
                                         static_cast<double>(f.logical_max - f.logical_min + 1);
                        x = std::round(std::sin(a));
                        y = -std::round(std::cos(a));
                    }
                    emit_value(m.channel, x, arrival);
                    emit_value(static_cast<std::uint16_t>(m.channel + 1), y, arrival);
                    break;
                }
            }
        }
        if (nav && navigation_ >= 0) emit_navigation(arrival);
    }

    // The six axes as a twist in tracking space (x right, y up, z toward the viewer). HID's
    // axes (HUT 1.3, 4.2) run X left to right, Y far to near, Z high to low: tracking
    // (x, y, z) = (X, -Z, Y), a proper rotation, so the rotations map the same way.
    void emit_navigation(Time arrival) {
        Sample s;
        s.kind = ChannelKind::pose;
        s.channel = static_cast<std::uint16_t>(navigation_);
        s.arrival = arrival;
        s.pose.linear_velocity = {twist_[0], -twist_[2], twist_[1]};
        s.pose.angular_velocity = {twist_[3], -twist_[5], twist_[4]};
        s.pose.validity = kLinearVelocityValid | kAngularVelocityValid;
        emit(s);
    }

    std::unique_ptr<Descriptor> desc_;
    ReportDecoder decoder_;
    std::vector<std::int64_t> values_;
    std::array<std::vector<Mapping>, 256> by_report_;
    GenericOptions options_;
    int navigation_ = -1;
    std::array<double, 6> twist_{};
};

std::vector<ProbeKey> usage_probes(std::initializer_list<std::uint16_t> usages) {
    std::vector<ProbeKey> keys;
    for (std::uint16_t u : usages) {
        ProbeKey k;
        k.transport = TransportKind::hid;
        k.usage_page = kPageGenericDesktop;
        k.usage = u;
        keys.push_back(k);
    }
    return keys;
}

Result<std::unique_ptr<Device>> open_generic(const DeviceDescriptor& d, Transport transport, std::string driver,
                                             bool multi_axis, GenericOptions o) {
    if (!transport.hid) return Error{"not a HID transport"};
    auto bytes = transport.hid->report_descriptor();
    if (!bytes) return Error{"cannot read the report descriptor: " + bytes.error().message};
    auto desc = parse_report_descriptor(*bytes);
    if (!desc) return Error{"report descriptor: " + desc.error().message};
    auto owned = std::make_unique<Descriptor>(std::move(*desc));
    Plan p = plan(*owned, multi_axis);
    auto device = std::make_unique<GenericDevice>(d, std::move(driver), std::move(transport.hid), std::move(owned),
                                                  std::move(p), o);
    return std::unique_ptr<Device>(std::move(device));
}

}  // namespace

double normalize_axis(std::int64_t v, std::int64_t lmin, std::int64_t lmax, bool one_sided_axis, double dead_zone) {
    if (lmax <= lmin) return 0;
    const double u = std::clamp(static_cast<double>(v - lmin) / static_cast<double>(lmax - lmin), 0.0, 1.0);
    if (one_sided_axis) return u;
    double c = 2 * u - 1;
    if (dead_zone > 0) {
        const double a = std::abs(c);
        c = a <= dead_zone ? 0.0 : std::copysign((a - dead_zone) / (1 - dead_zone), c);
    }
    return c;
}

std::vector<ProbeKey> GenericDriver::probes() const { return usage_probes({0x04, 0x05}); }

Result<std::unique_ptr<Device>> GenericDriver::open(const DeviceDescriptor& d, Transport transport) {
    return open_generic(d, std::move(transport), std::string(name()), false, options_);
}

std::vector<ProbeKey> MultiAxisDriver::probes() const { return usage_probes({0x08}); }

Result<std::unique_ptr<Device>> MultiAxisDriver::open(const DeviceDescriptor& d, Transport transport) {
    return open_generic(d, std::move(transport), std::string(name()), true, options_);
}

}  // namespace vergence::devices::hid
