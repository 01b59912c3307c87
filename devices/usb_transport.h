// How USB drivers reach a device: asynchronous control, interrupt and bulk transfers, as
// libusb submits them. A transfer is submitted and completes later; drivers read completions
// with a timeout. libusb implements it for hardware; sims/ and devices/replay/ for simulated
// and recorded devices.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "base/result.h"
#include "base/time.h"

namespace vergence::devices {

struct UsbEndpointInfo {
    std::uint8_t address = 0;  // bit 7 set: IN
    std::uint8_t attributes = 0;  // bits 0-1: 0 control, 1 isochronous, 2 bulk, 3 interrupt
    std::uint16_t max_packet = 0;
    std::uint8_t interval = 0;
};

struct UsbDeviceInfo {
    std::string path;  // "usb:001/002", sim:..., replay:...
    std::string name, serial;
    std::uint16_t vendor = 0, product = 0;
    std::uint8_t interface_class = 0, interface_subclass = 0, interface_protocol = 0;
    std::uint8_t interface_number = 0;
    std::vector<UsbEndpointInfo> endpoints;  // of the claimed interface, when known
};

enum class UsbTransferType : std::uint8_t { control, interrupt, bulk };
std::string_view usb_transfer_type_name(UsbTransferType t);

struct UsbSetup {
    std::uint8_t request_type = 0, request = 0;
    std::uint16_t value = 0, index = 0, length = 0;
    bool operator==(const UsbSetup&) const = default;
};

struct UsbTransfer {
    UsbTransferType type = UsbTransferType::interrupt;
    std::uint8_t endpoint = 0;  // bit 7 set: IN (device to host)
    UsbSetup setup;  // control transfers
    std::vector<std::uint8_t> data;  // OUT: the bytes sent; IN: ignored (length gives the size)
    std::uint16_t length = 0;  // IN: bytes asked for
    bool in() const { return endpoint & 0x80; }
};

enum class UsbStatus : std::uint8_t { completed, timed_out, stalled, no_device, overflow, error, cancelled };
std::string_view usb_status_name(UsbStatus s);

struct UsbCompletion {
    std::uint64_t id = 0;  // as returned by submit()
    Time completed = 0;  // runtime timeline
    UsbStatus status = UsbStatus::completed;
    std::vector<std::uint8_t> data;  // IN: the bytes received; OUT: empty
};

class UsbTransport {
public:
    virtual ~UsbTransport() = default;
    virtual const UsbDeviceInfo& info() const = 0;
    // Queues a transfer and returns its id. An error means the device is gone.
    virtual Result<std::uint64_t> submit(const UsbTransfer& transfer) = 0;
    // The next completed transfer, waiting at most `timeout`; nullopt when none.
    virtual Result<std::optional<UsbCompletion>> next_completion(Duration timeout) = 0;
};

}  // namespace vergence::devices
