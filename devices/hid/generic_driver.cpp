#include "devices/hid/generic_driver.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "devices/hid/report_descriptor.h"
#include "devices/hid/report_fields.h"
#include "devices/hid/usages.h"

namespace vergence::devices::hid {
namespace {

enum class Kind { axis, one_sided_axis, relative_axis, button, array_button, hat };

struct Mapping {
    std::uint8_t report_id = 0;
    std::size_t report = 0, field = 0;  // indices into the descriptor's reports and their fields
    std::uint32_t element = 0;  // variable fields: which element
    std::uint32_t usage = 0;    // array buttons: the usage that means pressed
    Kind kind = Kind::axis;
    std::uint16_t channel = 0;  // hats: the x channel, y follows
};

class GenericDevice final : public Device {
public:
    GenericDevice(const DeviceDescriptor& d, std::unique_ptr<HidTransport> t, Descriptor desc,
                  std::vector<ChannelInfo> channels, std::vector<Mapping> maps, GenericOptions o)
        : Device(d, "hid-generic", std::move(channels)), transport_(std::move(t)), desc_(std::move(desc)),
          maps_(std::move(maps)), options_(o), last_(this->channels().size(), std::nan("")) {}

    Result<bool> read_input(Duration timeout) override {
        auto r = transport_->read(timeout);
        if (!r) return r.error();
        if (!*r) return false;
        const HidReport& rep = **r;
        Sample raw;
        raw.kind = ChannelKind::raw;
        raw.channel = 0;
        raw.arrival = rep.arrival;
        raw.raw.size = static_cast<std::uint16_t>(std::min(rep.data.size(), kMaxRawBytes));
        raw.raw.truncated = rep.data.size() > kMaxRawBytes;
        std::copy_n(rep.data.begin(), raw.raw.size, raw.raw.bytes.begin());
        emit(raw);
        const std::uint8_t id = desc_.numbered && !rep.data.empty() ? rep.data[0] : 0;
        const std::span<const std::uint8_t> bytes(rep.data);
        for (const Mapping& m : maps_) {
            if (m.report_id != id) continue;
            const Field& f = desc_.reports[m.report].fields[m.field];
            switch (m.kind) {
                case Kind::axis:
                case Kind::one_sided_axis:
                    set(m.channel, normalize_axis(logical_value(f, bytes, m.element), f.logical_min, f.logical_max,
                                                  m.kind == Kind::one_sided_axis, options_.dead_zone),
                        rep.arrival);
                    break;
                case Kind::relative_axis:
                    set(m.channel, static_cast<double>(logical_value(f, bytes, m.element)), rep.arrival, true);
                    break;
                case Kind::button: set(m.channel, logical_value(f, bytes, m.element) != 0 ? 1 : 0, rep.arrival); break;
                case Kind::array_button: {
                    const auto active = active_usages(f, bytes);
                    set(m.channel, std::find(active.begin(), active.end(), m.usage) != active.end() ? 1 : 0, rep.arrival);
                    break;
                }
                case Kind::hat: {
                    // Positions lmin..lmax go round clockwise from north; outside: centred.
                    const std::int64_t v = logical_value(f, bytes, m.element);
                    double x = 0, y = 0;
                    if (v >= f.logical_min && v <= f.logical_max) {
                        const double a = 2 * std::numbers::pi * static_cast<double>(v - f.logical_min) /
                                         static_cast<double>(f.logical_max - f.logical_min + 1);
                        x = std::round(std::sin(a));
                        y = std::round(std::cos(a));
                    }
                    set(m.channel, x, rep.arrival);
                    set(static_cast<std::uint16_t>(m.channel + 1), y, rep.arrival);
                    break;
                }
            }
        }
        return true;
    }

private:
    // Emits a channel's value when it changed (relative axes: every report).
    void set(std::uint16_t channel, double v, Time arrival, bool always = false) {
        if (!always && last_[channel] == v) return;
        last_[channel] = v;
        Sample s;
        s.kind = channels()[channel].kind;
        s.channel = channel;
        s.arrival = arrival;
        s.value = v;
        emit(s);
    }

    std::unique_ptr<HidTransport> transport_;
    Descriptor desc_;
    std::vector<Mapping> maps_;
    GenericOptions options_;
    std::vector<double> last_;
};

}  // namespace

double normalize_axis(std::int64_t v, std::int64_t lmin, std::int64_t lmax, bool one_sided, double dead_zone) {
    if (lmax <= lmin) return 0;
    const double u = std::clamp(static_cast<double>(v - lmin) / static_cast<double>(lmax - lmin), 0.0, 1.0);
    if (one_sided) return u;
    double c = 2 * u - 1;
    if (dead_zone > 0) {
        const double a = std::abs(c);
        c = a <= dead_zone ? 0.0 : std::copysign((a - dead_zone) / (1 - dead_zone), c);
    }
    return c;
}

std::vector<ProbeKey> GenericDriver::probes() const {
    std::vector<ProbeKey> keys;
    for (std::uint16_t u : {std::uint16_t{0x04}, std::uint16_t{0x05}, std::uint16_t{0x08}}) {
        ProbeKey k;
        k.transport = TransportKind::hid;
        k.usage_page = kPageGenericDesktop;
        k.usage = u;
        keys.push_back(k);
    }
    return keys;
}

Result<std::unique_ptr<Device>> GenericDriver::open(const DeviceDescriptor& d, Transport transport) {
    if (!transport.hid) return Error{"not a HID transport"};
    auto bytes = transport.hid->report_descriptor();
    if (!bytes) return Error{"cannot read the report descriptor: " + bytes.error().message};
    auto desc = parse_report_descriptor(*bytes);
    if (!desc) return Error{"report descriptor: " + desc.error().message};

    // Channels and mappings, in descriptor order.
    std::vector<ChannelInfo> channels = {{ChannelKind::raw, "report", "", 0, 0}};
    std::vector<Mapping> maps;
    auto add_channel = [&](ChannelInfo c) {
        for (std::size_t i = 0; i < channels.size(); ++i)
            if (channels[i].name == c.name) return static_cast<std::uint16_t>(i);
        channels.push_back(std::move(c));
        return static_cast<std::uint16_t>(channels.size() - 1);
    };
    for (std::size_t ri = 0; ri < desc->reports.size(); ++ri) {
        const Report& r = desc->reports[ri];
        if (r.type != ReportType::input) continue;
        for (std::size_t fi = 0; fi < r.fields.size(); ++fi) {
            const Field& f = r.fields[fi];
            if (f.constant()) continue;
            if (!f.variable()) {
                for (std::uint32_t u : f.usages) {
                    if ((u >> 16) != kPageButton || !(u & 0xFFFF)) continue;
                    maps.push_back({r.id, ri, fi, 0, u, Kind::array_button,
                                    add_channel({ChannelKind::button, channel_name(u), "", 0, 1})});
                }
                continue;
            }
            for (std::uint32_t e = 0; e < f.count && e < f.usages.size(); ++e) {
                const std::uint32_t u = f.usages[e];
                Mapping m{r.id, ri, fi, e, u, Kind::axis, 0};
                if (u == kHat) {
                    m.kind = Kind::hat;
                    m.channel = add_channel({ChannelKind::axis, "hat x", "", -1, 1});
                    add_channel({ChannelKind::axis, "hat y", "", -1, 1});
                } else if ((u >> 16) == kPageButton) {
                    m.kind = Kind::button;
                    m.channel = add_channel({ChannelKind::button, channel_name(u), "", 0, 1});
                } else {
                    const std::string name = channel_name(u);
                    if (name.empty()) continue;
                    if (f.flags & kRelative) {
                        m.kind = Kind::relative_axis;
                        m.channel = add_channel({ChannelKind::axis, name, "counts", static_cast<double>(f.logical_min),
                                                 static_cast<double>(f.logical_max)});
                    } else if (u == kAccelerator || u == kBrake) {
                        m.kind = Kind::one_sided_axis;
                        m.channel = add_channel({ChannelKind::axis, name, "", 0, 1});
                    } else {
                        m.channel = add_channel({ChannelKind::axis, name, "", -1, 1});
                    }
                }
                maps.push_back(m);
            }
        }
    }
    return std::unique_ptr<Device>(std::make_unique<GenericDevice>(d, std::move(transport.hid), std::move(*desc),
                                                                   std::move(channels), std::move(maps), options_));
}

}  // namespace vergence::devices::hid
