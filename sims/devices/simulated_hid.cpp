#include "sims/devices/simulated_hid.h"

#include <algorithm>
#include <set>

#include "devices/hid/report_fields.h"

namespace vergence::sims {

using namespace devices::hid;

Result<std::unique_ptr<SimulatedHidTransport>> SimulatedHidTransport::create(SimulatedHidConfig config, Clock& clock,
                                                                             Time epoch) {
    auto d = parse_report_descriptor(config.descriptor);
    if (!d) return Error{"simulated HID device " + config.info.path + ": " + d.error().message};
    std::set<std::uint32_t> known;
    for (const Report& r : d->reports)
        if (r.type == ReportType::input)
            for (const Field& f : r.fields) known.insert(f.usages.begin(), f.usages.end());
    for (std::size_t i = 0; i < config.script.size(); ++i) {
        if (!known.contains(config.script[i].usage)) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "0x%08x", config.script[i].usage);
            return Error{"simulated HID device " + config.info.path + ": step " + std::to_string(i) + " sets usage " +
                         buf + ", which no input report has"};
        }
        if (i && config.script[i].t < config.script[i - 1].t)
            return Error{"simulated HID device " + config.info.path + ": step " + std::to_string(i) +
                         " is earlier than the one before it"};
    }
    for (std::size_t i = 1; i < config.raw_reports.size(); ++i)
        if (config.raw_reports[i].t < config.raw_reports[i - 1].t)
            return Error{"simulated HID device " + config.info.path + ": raw report " + std::to_string(i) +
                         " is earlier than the one before it"};
    return std::unique_ptr<SimulatedHidTransport>(
        new SimulatedHidTransport(std::move(config), std::move(*d), clock, epoch));
}

std::vector<std::uint8_t> encode_report(const Report& r, const std::vector<std::vector<std::int64_t>>& values) {
    std::vector<std::uint8_t> bytes = blank_report(r);
    for (std::size_t fi = 0; fi < r.fields.size() && fi < values.size(); ++fi) {
        const Field& f = r.fields[fi];
        for (std::uint32_t e = 0; e < f.count && e < values[fi].size(); ++e)
            write_bits(bytes, f.start_bit + e * f.size, f.size, static_cast<std::uint64_t>(values[fi][e]));
    }
    return bytes;
}

SimulatedHidTransport::SimulatedHidTransport(SimulatedHidConfig c, Descriptor d, Clock& clock, Time epoch)
    : config_(std::move(c)), desc_(std::move(d)), clock_(clock), epoch_(epoch),
      next_periodic_(epoch + config_.report_interval) {}

std::vector<std::uint8_t> SimulatedHidTransport::current_report(std::uint8_t id) const {
    const Report* r = desc_.find(ReportType::input, id);
    if (!r) return {};
    std::vector<std::uint8_t> bytes = blank_report(*r);
    for (const Field& f : r->fields) {
        if (f.constant()) continue;
        if (f.variable()) {
            for (std::uint32_t e = 0; e < f.count && e < f.usages.size(); ++e) {
                const auto it = values_.find(f.usages[e]);
                // Unset values: a field with a null state starts at its null value (just past
                // the logical maximum), others at 0 clamped into their logical range.
                std::int64_t v = std::clamp<std::int64_t>(0, f.logical_min, f.logical_max);
                if (it != values_.end()) v = it->second;
                else if (f.flags & kNullState) v = f.logical_max + 1;
                write_bits(bytes, f.start_bit + e * f.size, f.size, static_cast<std::uint64_t>(v));
            }
        } else {
            // Array: the active usages' indices, in usage order, the rest empty.
            std::uint32_t slot = 0;
            for (std::size_t k = 0; k < f.usages.size() && slot < f.count; ++k) {
                const auto it = values_.find(f.usages[k]);
                if (it != values_.end() && it->second)
                    write_bits(bytes, f.start_bit + slot++ * f.size, f.size,
                               static_cast<std::uint64_t>(f.logical_min + static_cast<std::int64_t>(k)));
            }
        }
    }
    return bytes;
}

void SimulatedHidTransport::apply_due(Time now) {
    for (; next_raw_ < config_.raw_reports.size() && epoch_ + config_.raw_reports[next_raw_].t <= now; ++next_raw_)
        queue_.push_back({epoch_ + config_.raw_reports[next_raw_].t, config_.raw_reports[next_raw_].data});
    while (next_step_ < config_.script.size() && epoch_ + config_.script[next_step_].t <= now) {
        const Time t = epoch_ + config_.script[next_step_].t;
        std::set<std::uint8_t> touched;
        for (; next_step_ < config_.script.size() && epoch_ + config_.script[next_step_].t == t; ++next_step_) {
            const HidStep& s = config_.script[next_step_];
            values_[s.usage] = s.value;
            for (const Report& r : desc_.reports)
                if (r.type == ReportType::input)
                    for (const Field& f : r.fields)
                        if (std::find(f.usages.begin(), f.usages.end(), s.usage) != f.usages.end())
                            touched.insert(r.id);
        }
        for (std::uint8_t id : touched) queue_.push_back({t, current_report(id)});
    }
    if (config_.report_interval > 0) {
        while (next_periodic_ <= now) {
            for (const Report& r : desc_.reports)
                if (r.type == ReportType::input) queue_.push_back({next_periodic_, current_report(r.id)});
            next_periodic_ += config_.report_interval;
        }
    }
}

Result<std::optional<devices::HidReport>> SimulatedHidTransport::read(Duration timeout) {
    Time now = clock_.now();
    apply_due(now);
    if (queue_.empty() && timeout > 0) {
        Time next = now + timeout;
        if (next_step_ < config_.script.size()) next = std::min(next, epoch_ + config_.script[next_step_].t);
        if (config_.report_interval > 0) next = std::min(next, next_periodic_);
        if (next_raw_ < config_.raw_reports.size()) next = std::min(next, epoch_ + config_.raw_reports[next_raw_].t);
        clock_.sleep_until(next);
        apply_due(clock_.now());
    }
    if (queue_.empty()) return std::optional<devices::HidReport>();
    devices::HidReport r = std::move(queue_.front());
    queue_.pop_front();
    return std::optional<devices::HidReport>(std::move(r));
}

Status SimulatedHidTransport::write(std::span<const std::uint8_t> report) {
    received_.emplace_back(report.begin(), report.end());
    return {};
}

Result<std::vector<std::uint8_t>> SimulatedHidTransport::get_feature(std::uint8_t report_id, std::size_t length) {
    if (const auto it = config_.features.find(report_id); it != config_.features.end()) {
        std::vector<std::uint8_t> bytes = it->second;
        bytes.resize(std::min(bytes.size(), length));
        return bytes;
    }
    const Report* r = desc_.find(ReportType::feature, report_id);
    if (!r) return Error{"no feature report " + std::to_string(report_id)};
    std::vector<std::uint8_t> bytes = blank_report(*r);
    bytes.resize(std::min(bytes.size(), length));
    return bytes;
}

Status SimulatedHidTransport::set_feature(std::span<const std::uint8_t> report) {
    received_.emplace_back(report.begin(), report.end());
    return {};
}

}  // namespace vergence::sims
