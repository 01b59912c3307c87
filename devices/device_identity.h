// A device's identity as each layer names it: the DeviceDescriptor that enumeration and the
// hub work with, the HidDeviceInfo and UsbDeviceInfo that transports carry, the role a device
// takes when the application names none, and the identity fields that session.json and
// `devices --json` write (docs/FORMATS.md).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "devices/device.h"

namespace vergence::devices {

inline constexpr std::uint16_t kOculusVendor = 0x2833;  // Oculus VR (the Rift DK2: 2833:0021)

// A HID device's descriptor from its transport's info: path, name, serial, bus, vendor and
// product, transport hid. The finder sets the rest (source, usage page and usage, role).
DeviceDescriptor hid_descriptor(const HidDeviceInfo& info);
// What a HID transport is opened with for a descriptor: path, name, serial, bus, vendor and
// product (no physical path: the node's ioctls give it).
HidDeviceInfo hid_info(const DeviceDescriptor& d);
// What a USB transport is opened with for a descriptor: path, name, serial, vendor, product
// and the interface (class, subclass, protocol, number); the endpoints are the opener's.
UsbDeviceInfo usb_info(const DeviceDescriptor& d);

// The role of a HID device that nothing else names: an Oculus device is a head tracker
// ("head"), anything else a "controller".
std::string default_role(const DeviceDescriptor& d);

// Hands the descriptor's identity to field(key, value), one call a field: "path", "name",
// "serial", "role" (std::string), "bus", "vendor", "product" (std::uint16_t), and the
// transport's name (std::string) under `transport_key`: "kind" in session.json, "transport"
// in `devices --json` (both are contracts). With nlohmann::json:
//     for_each_identity_field(d, "kind", [&](std::string_view k, const auto& v) { o[std::string(k)] = v; });
template <class F>
void for_each_identity_field(const DeviceDescriptor& d, std::string_view transport_key, F&& field) {
    field(std::string_view("path"), d.path);
    field(std::string_view("name"), d.name);
    field(std::string_view("serial"), d.serial);
    field(std::string_view("role"), d.role);
    field(transport_key, std::string(transport_kind_name(d.transport)));
    field(std::string_view("bus"), d.bus);
    field(std::string_view("vendor"), d.vendor);
    field(std::string_view("product"), d.product);
}

}  // namespace vergence::devices
