#include "devices/can/can_device.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/quaternion.hpp>

namespace vergence::devices::can {
namespace {

glm::dquat yaw_pitch_roll(double yaw, double pitch, double roll) {
    return glm::angleAxis(yaw, glm::dvec3(0, 1, 0)) * glm::angleAxis(pitch, glm::dvec3(1, 0, 0)) *
           glm::angleAxis(roll, glm::dvec3(0, 0, -1));
}

double metres_per_unit(const std::string& unit) {
    if (unit == "mm") return 0.001;
    if (unit == "cm") return 0.01;
    return 1.0;
}

double radians_per_unit(const std::string& unit) {
    if (unit == "rad" || unit == "radian" || unit == "radians") return 1.0;
    return glm::pi<double>() / 180.0;  // degrees, DBC's usual unit for angles
}

}  // namespace

std::vector<ProbeKey> CanDriver::probes() const {
    ProbeKey k;
    k.transport = TransportKind::can;
    k.name = config_->name;
    return {k};
}

Result<std::unique_ptr<Device>> CanDriver::open(const DeviceDescriptor& d, Transport t) {
    if (!t.can) return Error{d.path + ": the CAN driver needs a CAN transport"};
    auto dev = CanDevice::open(d, config_, std::move(t.can), clock_);
    if (!dev) return dev.error();
    return std::unique_ptr<Device>(std::move(*dev));
}

namespace {
std::vector<ChannelInfo> channels_of(const CanDeviceConfig& c) {
    std::vector<ChannelInfo> out;
    for (const auto& a : c.axes)
        out.push_back({ChannelKind::axis, a.channel, "", std::min(a.to_min, a.to_max), std::max(a.to_min, a.to_max)});
    for (const auto& b : c.buttons) out.push_back({ChannelKind::button, b.channel, "", 0, 1});
    for (const auto& p : c.poses) out.push_back({ChannelKind::pose, p.channel, "", 0, 0});
    out.push_back({ChannelKind::raw, "frame", "", 0, 0});
    return out;
}
}  // namespace

CanDevice::CanDevice(const DeviceDescriptor& d, std::shared_ptr<const CanDeviceConfig> config,
                     std::unique_ptr<CanTransport> t, Clock& clock)
    : Device(d, "can-dbc", channels_of(*config), 4096), config_(std::move(config)), transport_(std::move(t)),
      clock_(clock) {
    const CanDeviceConfig& c = *config_;
    // Channels the description names after gamepad controls, or numbered as a generic pad's,
    // are those controls (devices/gamepad.h): the example wheel's paddles are buttons 1 and 3.
    set_gamepad(described_gamepad_table());
    raw_channel_ = channel_index("frame");
    const Time now = clock_.now();
    for (const Message* m : c.input_messages()) {
        InputMessage in{m, std::nullopt, std::nullopt, false};
        if (c.stale_after_ms) in.stale_after = static_cast<Duration>(*c.stale_after_ms * kNanosPerMilli);
        else if (m->cycle_time_ms) in.stale_after = static_cast<Duration>(3 * *m->cycle_time_ms * kNanosPerMilli);
        in.last_seen = now;  // counted from the open: a bus that never says anything goes stale too
        inputs_.push_back(in);
    }
    for (const OutputMapping& o : c.outputs) {
        const Message* m = c.dbc.message(o.target.message);
        auto it = std::find_if(out_messages_.begin(), out_messages_.end(),
                               [&](const OutputMessage& x) { return x.message == m; });
        if (it != out_messages_.end()) continue;
        OutputMessage om;
        om.message = m;
        if (m->cycle_time_ms) om.cycle = static_cast<Duration>(*m->cycle_time_ms * kNanosPerMilli);
        // Start values: GenSigStartValue (raw) where the DBC gives one, else raw 0.
        for (const Signal& s : m->signals) {
            auto bits = start_bits(s);  // parse_can_device refused the descriptions where this fails
            om.bits.push_back(bits ? *bits : 0);
        }
        om.next_due = now;
        om.dirty = !om.cycle;  // event-driven messages are sent once with their start values
        out_messages_.push_back(std::move(om));
    }
}

Result<std::unique_ptr<CanDevice>> CanDevice::open(const DeviceDescriptor& d,
                                                   std::shared_ptr<const CanDeviceConfig> config,
                                                   std::unique_ptr<CanTransport> t, Clock& clock) {
    std::vector<CanFilter> filters;
    for (const Message* m : config->input_messages()) {
        // Exact id and id width (the EFF flag in the mask), data frames only (RTR in the mask).
        constexpr std::uint32_t kEff = 0x80000000u, kRtr = 0x40000000u;
        const std::uint32_t id = m->id | (m->extended ? kEff : 0);
        filters.push_back({id, (m->extended ? 0x1FFFFFFFu : 0x7FFu) | kEff | kRtr, false});
    }
    // Only outputs: receive nothing but error frames (a filter no data frame passes).
    if (filters.empty()) filters.push_back({0, 0xFFFFFFFFu, false});
    if (Status s = t->set_filters(filters); !s) return s.error();
    return std::unique_ptr<CanDevice>(new CanDevice(d, std::move(config), std::move(t), clock));
}

std::vector<ChannelInfo> CanDevice::outputs() const {
    std::vector<ChannelInfo> out;
    for (const OutputMapping& o : config_->outputs) {
        const Signal* s = config_->dbc.message(o.target.message)->signal(o.target.signal);
        out.push_back({ChannelKind::axis, o.name, s->unit, s->has_range() ? s->min : -HUGE_VAL,
                       s->has_range() ? s->max : HUGE_VAL});
    }
    return out;
}

Status CanDevice::set_output(std::string_view name, double value) {
    for (const OutputMapping& o : config_->outputs) {
        if (o.name != name) continue;
        const Message* m = config_->dbc.message(o.target.message);
        const Signal* s = m->signal(o.target.signal);
        auto bits = encode_value(*s, value);
        if (!bits) return Error{descriptor().path + ": output " + o.name + ": " + bits.error().message};
        std::lock_guard lock(outputs_mutex_);
        for (OutputMessage& om : out_messages_) {
            if (om.message != m) continue;
            const std::size_t i = static_cast<std::size_t>(s - m->signals.data());
            if (om.bits[i] != *bits) om.dirty = true;
            om.bits[i] = *bits;
        }
        return {};
    }
    return Device::set_output(name, value);
}

Status CanDevice::send_due(Time now) {
    std::vector<CanFrame> frames;
    {
        std::lock_guard lock(outputs_mutex_);
        for (OutputMessage& om : out_messages_) {
            const bool due = om.cycle ? now >= om.next_due : om.dirty;
            if (!due) continue;
            CanFrame f;
            f.id = om.message->id;
            f.extended = om.message->extended;
            f.fd = om.message->fd;
            f.len = static_cast<std::uint8_t>(om.message->size);
            for (std::size_t i = 0; i < om.message->signals.size(); ++i)
                insert_bits(bit_span(om.message->signals[i]), {f.data.data(), f.len}, om.bits[i]);
            frames.push_back(f);
            om.dirty = false;
            if (om.cycle) {
                // On the cycle's grid; a device read late skips the slots it missed.
                om.next_due += *om.cycle;
                if (om.next_due <= now) om.next_due = now + *om.cycle;
            }
        }
    }
    for (const CanFrame& f : frames) {
        // A frame that cannot go out (a full queue, the interface down) is reported, not
        // fatal: the next cycle sends the values again, and a vanished interface shows in
        // the next read.
        if (Status s = transport_->write(f); !s) {
            if (s.error().message != last_send_error_)
                warn("output " + std::string(f.fd ? "FD " : "") + "frame not sent: " + s.error().message);
            last_send_error_ = s.error().message;
            continue;
        }
        last_send_error_.clear();
        ++sent_;
    }
    return {};
}

Duration CanDevice::wait_limit(Time now, Duration timeout) const {
    Duration limit = timeout;
    for (const OutputMessage& om : out_messages_)
        if (om.cycle) limit = std::min(limit, std::max<Duration>(0, om.next_due - now));
    for (const InputMessage& in : inputs_)
        if (in.stale_after && in.last_seen && !in.stale)
            limit = std::min(limit, std::max<Duration>(0, *in.last_seen + *in.stale_after + 1 - now));
    return limit;
}

void CanDevice::check_stale(Time now) {
    std::string stale;
    for (InputMessage& in : inputs_) {
        in.stale = in.stale_after && in.last_seen && now - *in.last_seen > *in.stale_after;
        if (in.stale && stale.empty())
            stale = "stale: no " + in.message->name + " for more than " +
                    std::to_string(*in.stale_after / kNanosPerMilli) + " ms";
    }
    // Both can hold at once: a controller gone bus-off is also silent.
    set_status(bus_state_.empty() ? stale : stale.empty() ? bus_state_ : bus_state_ + ", " + stale);
}

void CanDevice::handle_error(const CanFrame& f) {
    const CanErrorReport r = describe_error_frame(f);
    std::string conditions;
    for (const std::string& c : r.conditions) conditions += (conditions.empty() ? "" : ", ") + c;
    if (!r.state.empty()) bus_state_ = r.state == "error-active" || r.state == "restarted" ? "" : r.state;
    // States become the status; events (lost arbitration, protocol errors) are reported
    // as they come.
    if (r.state.empty()) warn("CAN error frame: " + conditions);
}

void CanDevice::handle(const CanFrame& f) {
    if (raw_channel_ >= 0) {
        std::array<std::uint8_t, 68> frame{};
        const std::uint32_t id = can_id_with_flags(f);
        for (int i = 0; i < 4; ++i) frame[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(id >> (8 * i));
        std::copy_n(f.data.begin(), f.len, frame.begin() + 4);
        emit(raw_sample(static_cast<std::uint16_t>(raw_channel_), f.arrival, {frame.data(), 4u + f.len}));
    }
    if (f.error) {
        handle_error(f);
        return;
    }
    if (f.rtr) return;
    auto in = std::find_if(inputs_.begin(), inputs_.end(), [&](const InputMessage& x) {
        return x.message->id == f.id && x.message->extended == f.extended;
    });
    if (in == inputs_.end()) return;
    in->last_seen = f.arrival;
    const DecodedMessage dm = decode_message(*in->message, f);
    const Message& m = *in->message;
    auto value_of = [&](const std::string& signal) -> const DecodedSignal* {
        for (const DecodedSignal& d : dm.signals)
            if (d.signal->name == signal) return &d;
        return nullptr;
    };
    const CanDeviceConfig& c = *config_;
    std::uint16_t ch = 0;
    for (const AxisMapping& a : c.axes) {
        if (a.source.message == m.name)
            if (const DecodedSignal* d = value_of(a.source.signal)) {
                const double u = std::clamp((d->value - a.from_min) / (a.from_max - a.from_min), 0.0, 1.0);
                emit_value(ch, a.to_min + u * (a.to_max - a.to_min), f.arrival);
            }
        ++ch;
    }
    for (const ButtonMapping& b : c.buttons) {
        if (b.source.message == m.name)
            if (const DecodedSignal* d = value_of(b.source.signal)) {
                const bool pressed = b.threshold     ? d->value >= *b.threshold
                                     : b.float_value ? d->value == *b.float_value
                                                     : d->raw == *b.value;
                emit_value(ch, pressed ? 1.0 : 0.0, f.arrival);
            }
        ++ch;
    }
    for (const PoseMapping& p : c.poses) {
        if (p.message == m.name) {
            Sample s;
            s.kind = ChannelKind::pose;
            s.channel = ch;
            s.arrival = f.arrival;
            double angle[3] = {0, 0, 0};
            bool have_position = false, have_orientation = false;
            for (std::size_t k = 0; k < 3; ++k) {
                if (const DecodedSignal* d = p.position[k].empty() ? nullptr : value_of(p.position[k])) {
                    s.pose.position[static_cast<int>(k)] = d->value * metres_per_unit(d->signal->unit);
                    have_position = true;
                }
                if (const DecodedSignal* d = p.orientation[k].empty() ? nullptr : value_of(p.orientation[k])) {
                    angle[k] = d->value * radians_per_unit(d->signal->unit);
                    have_orientation = true;
                }
            }
            s.pose.orientation = yaw_pitch_roll(angle[0], angle[1], angle[2]);
            s.pose.validity = (have_position ? kPositionValid : 0u) | (have_orientation ? kOrientationValid : 0u);
            if (s.pose.validity) emit(s);
        }
        ++ch;
    }
}

Result<bool> CanDevice::read_input(Duration timeout) {
    Time now = clock_.now();
    (void)send_due(now);
    auto f = transport_->read(wait_limit(now, timeout));
    if (!f) return f.error();
    now = clock_.now();
    if (*f) handle(**f);
    (void)send_due(now);
    check_stale(now);
    return f->has_value();
}

}  // namespace vergence::devices::can
