#include "devices/pose_driver.h"

namespace vergence::devices {
namespace {

class PoseStreamDevice final : public Device {
public:
    PoseStreamDevice(const DeviceDescriptor& d, std::unique_ptr<PoseStream> stream)
        : Device(d, "pose-stream", {ChannelInfo{ChannelKind::pose, d.role.empty() ? "pose" : d.role, "m", 0, 0}}),
          stream_(std::move(stream)) {}

    Result<bool> read_input(Duration timeout) override {
        auto r = stream_->read(timeout);
        if (std::string s = stream_->status(); s != status_) set_status(status_ = std::move(s));
        if (!r) return r.error();
        if (!*r) return false;
        const PoseReading& p = **r;
        Sample s;
        s.kind = ChannelKind::pose;
        s.channel = 0;
        s.arrival = p.arrival;
        s.device_time = p.sample.time;
        s.pose = p.sample.pose;
        emit(s);
        return true;
    }

private:
    std::unique_ptr<PoseStream> stream_;
    std::string status_;  // the stream's, as last set
};

}  // namespace

std::vector<ProbeKey> PoseStreamDriver::probes() const {
    ProbeKey k;
    k.transport = TransportKind::pose;
    return {k};
}

Result<std::unique_ptr<Device>> PoseStreamDriver::open(const DeviceDescriptor& d, Transport transport) {
    if (!transport.pose) return Error{"not a pose stream"};
    return std::unique_ptr<Device>(std::make_unique<PoseStreamDevice>(d, std::move(transport.pose)));
}

}  // namespace vergence::devices
