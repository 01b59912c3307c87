#include "devices/device_identity.h"

namespace vergence::devices {

DeviceDescriptor hid_descriptor(const HidDeviceInfo& info) {
    DeviceDescriptor d;
    d.path = info.path;
    d.serial = info.serial;
    d.name = info.name;
    d.transport = TransportKind::hid;
    d.bus = info.bus;
    d.vendor = info.vendor;
    d.product = info.product;
    return d;
}

namespace {

// What the descriptor and both transports' infos name alike.
template <class Info>
Info identity_info(const DeviceDescriptor& d) {
    Info info;
    info.path = d.path;
    info.name = d.name;
    info.serial = d.serial;
    info.vendor = d.vendor;
    info.product = d.product;
    return info;
}

}  // namespace

HidDeviceInfo hid_info(const DeviceDescriptor& d) {
    auto info = identity_info<HidDeviceInfo>(d);
    info.bus = d.bus;
    return info;
}

UsbDeviceInfo usb_info(const DeviceDescriptor& d) {
    auto info = identity_info<UsbDeviceInfo>(d);
    info.interface_class = d.interface_class;
    info.interface_subclass = d.interface_subclass;
    info.interface_protocol = d.interface_protocol;
    info.interface_number = d.interface_number;
    return info;
}

std::string default_role(const DeviceDescriptor& d) { return d.vendor == kOculusVendor ? "head" : "controller"; }

}  // namespace vergence::devices
