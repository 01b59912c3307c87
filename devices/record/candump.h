// can-utils' candump log format (written by `candump -l`, read by canplayer, log2long and
// python-can), one frame per line, in lib.c's notation (parse_canframe, sprint_canframe):
//     (1436509052.249713) vcan0 123#DEADBEEF        classic, 11-bit id
//     (1436509052.249713) vcan0 1F334455#11.22.33   29-bit id, bytes may be '.'-separated
//     (1436509052.249713) vcan0 123#1122334455667788_9   8 bytes sent with the raw DLC 9..F
//     (1436509052.249713) vcan0 123#R               remote request (123#R5: with a length;
//                                                   123#R8_9: length 8, raw DLC 9)
//     (1436509052.249713) vcan0 20000080#0000...    error frame (CAN_ERR_FLAG in the id)
//     (1436509052.249713) vcan0 123##1112233        CAN FD: '##', a flags nibble (1 BRS,
//                                                   2 ESI, 4 FDF), then up to 64 bytes
// Timestamps have six (or nine) decimals. This writer uses six, as candump does, and
// counts seconds from the start of the recording; frames are written as sprint_canframe
// writes them (upper case, FD flags with CANFD_FDF), so a log read and written back is what
// can-utils writes. docs/FORMATS.md lists what parse_canframe reads past (characters after a
// complete frame, an 11-bit id above 7FF, the RTR flag with data), read here as it reads it.
#pragma once

#include <string>
#include <vector>

#include "base/result.h"
#include "base/text_lines.h"
#include "devices/can_transport.h"

namespace vergence::devices::record {

struct CanLogEntry {
    Duration t = 0;  // the timestamp in nanoseconds (as written: since the epoch or the start)
    std::string interface;
    CanFrame frame;
};

struct CanLog {
    std::vector<CanLogEntry> entries;
    std::vector<std::string> warnings;
};

// One frame in candump's notation: "123#DEADBEEF", "123##5AA", "123#R", "7FF#R8_9".
std::string format_can_frame(const CanFrame& f);
// Reads what parse_canframe reads; where it reads past a part of the text (see above),
// `ignored` (when given) says what, else it is left empty.
Result<CanFrame> parse_can_frame(std::string_view text, std::string* ignored = nullptr);

// A log; frames read past a part are read as parse_canframe reads them, with one warning
// naming the first. A last line without a line end (text_lines.h): dropped in a `recorded`
// session's stream, kept with a warning in a file from another tool.
Result<CanLog> parse_candump(std::string_view text, const std::string& origin, bool recorded = false);
Result<CanLog> read_candump(const std::string& path, bool recorded = false);

class CandumpWriter {
public:
    static Result<CandumpWriter> create(const std::string& path);
    Status write(Duration since_start, const std::string& interface, const CanFrame& f);

private:
    explicit CandumpWriter(LineWriter w) : out_(std::move(w)) {}
    LineWriter out_;
};

}  // namespace vergence::devices::record
