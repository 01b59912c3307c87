// Vergence's text log of one USB device's transfers (docs/FORMATS.md), as libusb saw them:
//     D: 045e 028e ff 5d 01 Xbox 360 Controller    vendor product class subclass protocol name
//     S: 0.004000000 7 interrupt 81 32             submitted: time id type endpoint length
//     S: 0.005000000 8 interrupt 02 3 01 03 06     (OUT: the length, then the bytes)
//     S: 0.006000000 9 control 00 21 09 0200 0000 3 01 02 03   control: endpoint, then
//                                                   bmRequestType bRequest wValue wIndex and
//                                                   the wLength / OUT bytes as above
//     C: 0.008000000 7 completed 20 00 14 00 ...   completed: time id status length bytes
// Times are seconds since the start, with nine decimals.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "base/result.h"
#include "base/text_lines.h"
#include "devices/usb_transport.h"

namespace vergence::devices::record {

struct UsbSubmitEntry {
    Duration t = 0;
    std::uint64_t id = 0;
    UsbTransfer transfer;
    int line = 0;
};

struct UsbCompleteEntry {
    Duration t = 0;
    std::uint64_t id = 0;
    UsbStatus status = UsbStatus::completed;
    std::vector<std::uint8_t> data;
    int line = 0;
};

struct UsbLog {
    UsbDeviceInfo info;
    std::vector<std::variant<UsbSubmitEntry, UsbCompleteEntry>> entries;  // in file order
    std::vector<std::string> warnings;
};

// A last line without a line end (text_lines.h): dropped in a `recorded` session's stream,
// kept with a warning otherwise.
Result<UsbLog> parse_usb_log(std::string_view text, const std::string& origin, bool recorded = false);
Result<UsbLog> read_usb_log(const std::string& path, bool recorded = false);

// The log line of a submission, without the "S: " prefix and time (tests compare them).
std::string format_usb_transfer(const UsbTransfer& t);

class UsbLogWriter {
public:
    static Result<UsbLogWriter> create(const std::string& path, const UsbDeviceInfo& info);
    Status submitted(Duration t, std::uint64_t id, const UsbTransfer& transfer);
    Status completed(Duration t, const UsbCompletion& c);

private:
    explicit UsbLogWriter(LineWriter w) : out_(std::move(w)) {}
    LineWriter out_;
};

}  // namespace vergence::devices::record
