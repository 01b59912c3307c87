// USB gadgets through the kernel's configfs (Documentation/usb/gadget_configfs.rst), on a
// UDC such as dummy_hcd's dummy_udc.0: the virtual hardware lane's way of plugging a USB
// device into its own kernel. A gadget has one configuration with the functions added to
// it: a HID function (f_hid: the host sees a HID device, the gadget side writes input
// reports into /dev/hidgN) or a FunctionFS function (f_fs: a user-space program serves the
// endpoints, sims/xbox360_peer.h). bind() plugs it in, unbind() pulls it out.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::sims {

struct UsbGadgetConfig {
    std::string name = "vergence";  // its folder under usb_gadget/
    std::uint16_t vendor = 0x1209, product = 0x0001, bcd_device = 0x0100;
    std::string manufacturer = "Vergence", product_name = "Vergence test gadget", serial = "0001";
};

class UsbGadget {
public:
    // Fails when configfs gadgets are not available (modprobe libcomposite, mount configfs).
    static Result<std::unique_ptr<UsbGadget>> create(const UsbGadgetConfig& config);
    ~UsbGadget();  // unbinds and removes the gadget
    UsbGadget(const UsbGadget&) = delete;
    UsbGadget& operator=(const UsbGadget&) = delete;

    // A HID function: its report descriptor and the longest report it sends.
    Status add_hid(const std::string& instance, std::span<const std::uint8_t> descriptor, unsigned report_length);
    // A FunctionFS function; its endpoints live in a functionfs mount (see Xbox360Peer).
    Status add_ffs(const std::string& instance);
    // The gadget side of a HID function: /dev/hidgN.
    Result<std::string> hidg_path(const std::string& instance) const;

    // Plugs the gadget into a UDC (the first one there is when empty) and unplugs it.
    Status bind(const std::string& udc = "");
    Status unbind();
    bool bound() const { return bound_; }

private:
    explicit UsbGadget(std::string dir) : dir_(std::move(dir)) {}
    std::string dir_;
    std::vector<std::string> functions_;  // "hid.usb0", ...
    bool bound_ = false;
};

// The UDCs the kernel offers (/sys/class/udc).
std::vector<std::string> usb_device_controllers();

}  // namespace vergence::sims
