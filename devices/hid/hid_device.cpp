#include "devices/hid/hid_device.h"

namespace vergence::devices::hid {

HidDevice::HidDevice(const DeviceDescriptor& d, std::string driver, std::vector<ChannelInfo> channels,
                     std::unique_ptr<HidTransport> transport)
    : Device(d, std::move(driver), std::move(channels)), transport_(std::move(transport)) {}

Result<bool> HidDevice::read_input(Duration timeout) {
    auto r = transport_->read(timeout);
    if (std::string s = transport_->status(); s != transport_status_) set_status(transport_status_ = std::move(s));
    if (!r) return r.error();
    if (!*r) return false;
    const HidReport& rep = **r;
    emit(raw_sample(0, rep.arrival, rep.data));
    decode(rep.data, rep.arrival);
    return true;
}

void HidDevice::emit_imu(std::uint16_t imu_channel, std::uint16_t pose_channel, const ImuReading& reading, Time arrival,
                         Time device_time, ImuOrientation& filter) {
    Sample imu;
    imu.kind = ChannelKind::imu;
    imu.channel = imu_channel;
    imu.arrival = arrival;
    imu.device_time = device_time;
    imu.imu = reading;
    emit(imu);
    Sample pose;
    pose.kind = ChannelKind::pose;
    pose.channel = pose_channel;
    pose.arrival = arrival;
    pose.device_time = device_time;
    pose.pose = filter.update(reading.gyro_radps, reading.accel_mps2, device_time);
    emit(pose);
}

}  // namespace vergence::devices::hid
