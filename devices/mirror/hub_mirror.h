// A device hub's per-frame state mirrored onto another process's hub (the ranks of an MPI
// cluster): on the master, a HubRecorder watches the hub that owns the real devices and says
// after each update() what it did (devices unbound and bound, status changes, every sample
// drained, in drain order) as a HubDelta; encode() makes bytes of it for the wire; on each
// worker, decode() reads them back and a MirrorSource fed the delta makes the worker hub's next
// update() bind, drain and unbind the same, so that its proxies and channel_state() read as the
// master's do.
//
// Wire format (little-endian, fixed width; strings a u16 length then the bytes, at most 4096):
//   u32 magic "VHD1"
//   u32 n, n x removed handle                      handle: u32 index, u32 generation
//   u32 n, n x added: handle, descriptor (path, serial, name, role, source strings; u8
//        transport; u16 bus, vendor, product, usage page, usage; u8 interface class, subclass,
//        protocol, number), driver string, u16 channel count (at most 4096) x (u8 kind, name,
//        unit, f64 min, f64 max), gamepad: 15 buttons then 6 axes x (i16 channel or -1, i8 sign)
//   u32 n, n x status: handle, string
//   u32 n, n x sample: handle, i64 arrival, i64 device_time, u16 channel, u8 kind, u8 parts
//        (1 value, 2 pose, 4 imu, 8 raw: the parts that differ from a default Sample's), then
//        value f64; pose 13 x f64 (position, orientation w x y z, linear and angular velocity)
//        and u32 validity; imu 9 x f64 (accel, gyro, mag) and u8 valid; raw u16 size (at most
//        128), u8 truncated, u8 n, n bytes (n covers every non-zero byte, so nothing is lost).
//
// What the worker cannot tell from a delta: the order in which one master update unbound and
// bound devices. The worker unbinds first, as a hotplug source that reports removals first
// makes the master do (but reads out, then unbinds after, a device bound in the same update or
// left with more samples than its ring holds), so a proxy that matches both a device that went
// and one that came in the same update may end otherwise on the worker. A device bound and
// unbound within one update without a sample is not seen at all.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "base/result.h"
#include "devices/device.h"
#include "devices/gamepad.h"
#include "devices/hub.h"

namespace vergence::devices::mirror {

// A device that was bound in this update, as the master's hub has it.
struct MirroredDevice {
    DeviceHandle handle;  // the master's handle
    DeviceDescriptor descriptor;
    std::string driver;
    std::vector<ChannelInfo> channels;
    GamepadLayout gamepad;
};

// What one master hub.update() did, in order.
struct HubDelta {
    std::vector<DeviceHandle> removed;  // devices unbound
    std::vector<MirroredDevice> added;  // devices bound, in the master's slot order
    std::vector<std::pair<DeviceHandle, std::string>> statuses;  // status changes (and new devices' statuses)
    std::vector<std::pair<DeviceHandle, Sample>> samples;  // every sample drained, in drain order
};

// Appends the delta's bytes (the wire format above) to `out`. What the format cannot hold (a
// string over 4096 bytes, more than 4096 channels, a raw frame over 128 bytes) is a programming
// error of the device that made it: std::length_error.
void encode(const HubDelta& delta, std::vector<std::uint8_t>& out);
// Reads a delta from exactly `bytes`. Truncated, overlong or inconsistent input (a bad enum
// value, a count the remaining bytes cannot hold, a string over 4096 bytes, more than 4096
// channels, a gamepad control on a channel the device lacks, one handle added or removed twice)
// is an Error naming the byte offset and what was wrong. NaN is a value like any other.
Result<HubDelta> decode(std::span<const std::uint8_t> bytes);

// On the master: watches a hub through its sample listener (which it takes; the hub must
// outlive it, and the destructor clears the listener). Make it before the hub's first update:
// samples drained before are not seen.
class HubRecorder {
public:
    explicit HubRecorder(DeviceHub& hub);
    ~HubRecorder();
    HubRecorder(const HubRecorder&) = delete;
    HubRecorder& operator=(const HubRecorder&) = delete;

    // Called after each hub.update(): what it did since the last take(). Devices removed and
    // added by comparing hub.devices() with the last take (and those that came and went within
    // the update, seen by their samples), statuses that changed, the samples in drain order.
    // With reader threads (Mode::threaded) a status that changes between the update's drain
    // and take() reaches the workers' proxies one frame before the master's.
    HubDelta take();

private:
    void on_sample(DeviceHandle h, const Sample& s);

    DeviceHub& hub_;
    std::vector<std::pair<DeviceHandle, std::string>> known_;  // devices and statuses at the last take
    std::vector<DeviceSummary> seen_;  // devices first seen by a sample since the last take
    std::vector<std::pair<DeviceHandle, Sample>> samples_;
};

namespace detail {
struct MirrorState;  // shared by the source, its driver and its devices (mirror_source.cpp)
}

// On a worker: a DeviceSource (with its driver, added by add_mirror) through which the
// worker's hub binds, reads and unbinds what the master's did. The hub must be pumped
// (DeviceHub::Mode::pumped) and have no other sources; its handles may differ from the
// master's, which the mirror maps to its own devices.
class MirrorSource final : public DeviceSource {
public:
    ~MirrorSource() override;

    // Before each hub.update(t): the delta of the master's update at t.
    void feed(const HubDelta& delta);
    // Samples and statuses for a handle the mirror does not know (a delta missed or out of order).
    std::uint64_t dropped() const;

    std::string_view name() const override { return "mirror"; }
    std::vector<HotplugEvent> poll(Time now) override;
    Result<Transport> open(const DeviceDescriptor& d) override;

private:
    MirrorSource();
    friend MirrorSource& add_mirror(DeviceHub& hub);
    std::shared_ptr<detail::MirrorState> state_;
};

// Adds a MirrorSource and its driver to `hub` (which owns both) and returns the source.
MirrorSource& add_mirror(DeviceHub& hub);

}  // namespace vergence::devices::mirror
