// A simulated HID device: a report descriptor and a value script, producing the input
// reports a real device with that descriptor would send, through HidTransport. At each
// scripted time the values change and every input report holding a changed usage is sent
// (optionally also every `report_interval`, as devices that report periodically do). Values
// not yet set are 0 (clamped into the logical range), or the null value for fields with one.
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <vector>

#include "base/clock.h"
#include "devices/hid/report_descriptor.h"
#include "devices/hid_transport.h"

namespace vergence::sims {

// At time t (from the device's epoch) set `usage` to a logical value. For a usage in an
// array field, a non-zero value puts it among the active usages and zero takes it out.
struct HidStep {
    Time t = 0;
    std::uint32_t usage = 0;
    std::int64_t value = 0;
};

// A report sent as it is at time t (from the epoch): for devices whose reports are mostly
// vendor-defined, built byte by byte from a driver's layout.
struct RawHidReport {
    Time t = 0;
    std::vector<std::uint8_t> data;
};

struct SimulatedHidConfig {
    devices::HidDeviceInfo info;
    std::vector<std::uint8_t> descriptor;
    std::vector<HidStep> script;  // in time order
    Duration report_interval = 0;  // 0: only when something changes
    std::vector<RawHidReport> raw_reports;  // in time order, besides the scripted ones
    // Answers to feature report requests by report ID (byte 0 is the ID); IDs not here get
    // the descriptor's blank report.
    std::map<std::uint8_t, std::vector<std::uint8_t>> features;
};

// The bytes of a report with one logical value per element of every field, in field order
// (array fields: the indices their elements hold). Values are written as they are, so a
// test can also write ones outside the logical range.
std::vector<std::uint8_t> encode_report(const devices::hid::Report& r,
                                        const std::vector<std::vector<std::int64_t>>& values);

class SimulatedHidTransport final : public devices::HidTransport {
public:
    // Fails when the descriptor does not parse or the script names a usage it lacks.
    static Result<std::unique_ptr<SimulatedHidTransport>> create(SimulatedHidConfig config, Clock& clock, Time epoch);

    const devices::HidDeviceInfo& info() const override { return config_.info; }
    Result<std::vector<std::uint8_t>> report_descriptor() override { return config_.descriptor; }
    Result<std::optional<devices::HidReport>> read(Duration timeout) override;
    Status write(std::span<const std::uint8_t> report) override;
    Result<std::vector<std::uint8_t>> get_feature(std::uint8_t report_id, std::size_t length) override;
    Status set_feature(std::span<const std::uint8_t> report) override;

    // The output and feature reports the host sent, oldest first.
    const std::vector<std::vector<std::uint8_t>>& received() const { return received_; }
    // The input report the device would send now for a report ID (tests build reports with it).
    std::vector<std::uint8_t> current_report(std::uint8_t id) const;

private:
    SimulatedHidTransport(SimulatedHidConfig c, devices::hid::Descriptor d, Clock& clock, Time epoch);
    void apply_due(Time now);

    SimulatedHidConfig config_;
    devices::hid::Descriptor desc_;
    Clock& clock_;
    Time epoch_;
    std::size_t next_step_ = 0, next_raw_ = 0;
    Time next_periodic_;
    std::map<std::uint32_t, std::int64_t> values_;  // usage -> logical value
    std::deque<devices::HidReport> queue_;
    std::vector<std::vector<std::uint8_t>> received_;
};

}  // namespace vergence::sims
