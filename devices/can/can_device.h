// The driver of CAN devices described by the user (the description file: can_description.h).
// It decodes the mapped messages through the DBC, sends the outputs, marks the device stale
// when a message is missing for three cycle times, and reports the bus's error frames as the
// device's status.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "base/clock.h"
#include "devices/can/can_description.h"
#include "devices/device.h"

namespace vergence::devices::can {

// Opens devices whose descriptor carries the description's name.
class CanDriver final : public Driver {
public:
    CanDriver(CanDeviceConfig config, Clock& clock)
        : config_(std::make_shared<const CanDeviceConfig>(std::move(config))), clock_(clock) {}
    std::string_view name() const override { return "can-dbc"; }
    std::vector<ProbeKey> probes() const override;
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport t) override;
    const CanDeviceConfig& config() const { return *config_; }

private:
    std::shared_ptr<const CanDeviceConfig> config_;
    Clock& clock_;
};

class CanDevice final : public Device {
public:
    // The transport's filters are set to the mapped messages' ids.
    static Result<std::unique_ptr<CanDevice>> open(const DeviceDescriptor& d,
                                                   std::shared_ptr<const CanDeviceConfig> config,
                                                   std::unique_ptr<CanTransport> t, Clock& clock);
    Result<bool> read_input(Duration timeout) override;
    std::vector<ChannelInfo> outputs() const override;
    Status set_output(std::string_view name, double value) override;
    std::uint64_t frames_sent() const { return sent_; }

private:
    struct InputMessage {
        const Message* message;
        std::optional<Duration> stale_after;
        std::optional<Time> last_seen;
        bool stale = false;
    };
    struct OutputMessage {
        const Message* message;
        std::optional<Duration> cycle;  // none: sent when a value changes
        std::vector<std::uint64_t> bits;  // per signal, raw
        Time next_due = 0;
        bool dirty = false;
    };
    void handle(const CanFrame& f);
    void handle_error(const CanFrame& f);
    Status send_due(Time now);
    void check_stale(Time now);
    Duration wait_limit(Time now, Duration timeout) const;

    CanDevice(const DeviceDescriptor& d, std::shared_ptr<const CanDeviceConfig> config, std::unique_ptr<CanTransport> t,
              Clock& clock);
    std::shared_ptr<const CanDeviceConfig> config_;
    std::unique_ptr<CanTransport> transport_;
    Clock& clock_;
    std::vector<InputMessage> inputs_;
    std::mutex outputs_mutex_;
    std::vector<OutputMessage> out_messages_;
    std::uint64_t sent_ = 0;
    std::string bus_state_;  // from error frames
    std::string last_send_error_;
    int raw_channel_ = -1;
};

}  // namespace vergence::devices::can
