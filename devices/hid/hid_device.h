// The device of every HID driver: where a HID report becomes channel values. read_input()
// reads one input report from the HidTransport (waiting at most the timeout), emits it on the
// raw channel "report" (channel 0), and hands its bytes to the driver's decode(), which emits
// what the report means. Drivers only decode; reading, timeouts and a device that is gone are
// handled here.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "devices/device.h"
#include "devices/imu_filter.h"

namespace vergence::devices::hid {

class HidDevice : public Device {
public:
    // `channels` starts with the raw channel "report".
    HidDevice(const DeviceDescriptor& d, std::string driver, std::vector<ChannelInfo> channels,
              std::unique_ptr<HidTransport> transport);

    // False on timeout; an error when the transport says the device is gone.
    Result<bool> read_input(Duration timeout) final;

protected:
    // One input report, already on the raw channel: `report` as hidraw delivers it (the report
    // ID first when the device numbers its reports), `arrival` on the timeline.
    virtual void decode(std::span<const std::uint8_t> report, Time arrival) = 0;

    HidTransport& transport() { return *transport_; }

    // An IMU reading on `imu_channel` and the orientation `filter` makes of it on
    // `pose_channel`, both stamped with the reading's `device_time`.
    void emit_imu(std::uint16_t imu_channel, std::uint16_t pose_channel, const ImuReading& reading, Time arrival,
                  Time device_time, ImuOrientation& filter);

private:
    std::unique_ptr<HidTransport> transport_;
    std::string transport_status_;  // the transport's, as last set
};

}  // namespace vergence::devices::hid
