// The hid-recorder text format of hid-tools (read by its hid-replay and hid-decode):
//     # comment
//     D: 0                      which device the following lines are about (several devices)
//     R: 52 05 01 09 02 ...     report descriptor: length, then the bytes in hex
//     N: Vendor Product         name
//     P: usb-0000:00:14.0-6/input0   physical path (optional)
//     I: 3 093a 2510            bus, vendor, product in hex
//     E: 000001.959698 4 02 00 00 00   an input report: seconds.microseconds, length, bytes
// Event times count from the start of the recording. Feature reports the driver fetched are
// kept as comments, "# vergence feature: <length> <bytes>", so that hid-tools skips them and
// a replay can answer the same requests.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "base/result.h"
#include "base/text_lines.h"
#include "base/time.h"
#include "devices/hid_transport.h"

namespace vergence::devices::record {

struct HidEvent {
    Duration t = 0;  // since the start, microsecond resolution
    std::vector<std::uint8_t> data;
};

struct HidRecordedDevice {
    int index = 0;  // its D: number (0 when the file has none)
    HidDeviceInfo info;
    std::vector<std::uint8_t> descriptor;
    std::vector<HidEvent> events;
    std::map<std::uint8_t, std::vector<std::uint8_t>> features;  // by report ID (byte 0)
};

struct HidRecording {
    std::vector<HidRecordedDevice> devices;
    std::vector<std::string> warnings;  // e.g. a cut-off last line that was dropped
    HidRecordedDevice* find(int index);
};

Result<HidRecording> parse_hid_recording(std::string_view text, const std::string& origin);
Result<HidRecording> read_hid_recording(const std::string& path);

// Writes one device's recording; every line is flushed as it is written.
class HidRecorderWriter {
public:
    static Result<HidRecorderWriter> create(const std::string& path, const HidDeviceInfo& info,
                                            std::span<const std::uint8_t> descriptor);
    Status event(Duration since_start, std::span<const std::uint8_t> data);
    Status feature(std::span<const std::uint8_t> report);  // report ID in byte 0

private:
    explicit HidRecorderWriter(LineWriter w) : out_(std::move(w)) {}
    LineWriter out_;
};

// The text of one E: line (without "E: "), as the writer formats it.
std::string format_hid_event(Duration since_start, std::span<const std::uint8_t> data);

}  // namespace vergence::devices::record
