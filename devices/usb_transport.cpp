#include "devices/usb_transport.h"

namespace vergence::devices {

std::string_view usb_transfer_type_name(UsbTransferType t) {
    switch (t) {
        case UsbTransferType::control: return "control";
        case UsbTransferType::interrupt: return "interrupt";
        case UsbTransferType::bulk: return "bulk";
    }
    return "?";
}

std::string_view usb_status_name(UsbStatus s) {
    switch (s) {
        case UsbStatus::completed: return "completed";
        case UsbStatus::timed_out: return "timed-out";
        case UsbStatus::stalled: return "stalled";
        case UsbStatus::no_device: return "no-device";
        case UsbStatus::overflow: return "overflow";
        case UsbStatus::error: return "error";
        case UsbStatus::cancelled: return "cancelled";
    }
    return "?";
}

}  // namespace vergence::devices
