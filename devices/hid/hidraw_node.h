// What a Linux hidraw node tells about its device through ioctls (linux/hidraw.h): the report
// descriptor (HIDIOCGRDESCSIZE, HIDIOCGRDESC), bus and IDs (HIDIOCGRAWINFO), name and
// physical path (HIDIOCGRAWNAME, HIDIOCGRAWPHYS). hidapi 0.13 has no call for the descriptor,
// so the hidapi transport and `vergence hid-decode /dev/hidrawN` both ask the node.
#pragma once

#include <string>
#include <vector>

#include "base/result.h"
#include "devices/hid_transport.h"

namespace vergence::devices::hid {

struct HidrawNode {
    HidDeviceInfo info;
    std::vector<std::uint8_t> descriptor;
};

// What a caller will do with the node: hid-decode only reads; the transport reads input
// reports and writes output and feature reports (hidapi opens it O_RDWR).
enum class HidrawAccess { read, read_write };

// Opens `path` for `access` (O_NONBLOCK, O_NOCTTY, O_CLOEXEC) once it is known to be a hidraw
// node: a character device whose /sys/dev/char/MAJ:MIN/subsystem is the hidraw class. Other
// paths are refused before they are opened (missing, a regular file, a directory, a FIFO,
// which would wait for a writer, another driver's character device: a serial port waits for
// its carrier, a tty can become the controlling terminal, /dev/watchdog arms the watchdog),
// each saying what it is; permission problems name the udev rule to install.
Result<int> open_hidraw(const std::string& path, HidrawAccess access);

// Opens the node read-only and queries it (the refusals of open_hidraw).
Result<HidrawNode> query_hidraw(const std::string& path);
// The same on a descriptor already open.
Result<HidrawNode> query_hidraw_fd(int fd, const std::string& path);

// Whether `path` is a hidraw node this user can open with `access`, with the reason when it
// is not (the messages of open_hidraw), without keeping it open: for a device named on a
// command line, so a node the user may read but not write is refused at start with the
// udev rule, not when the transport opens it.
Status check_hidraw_node(const std::string& path, HidrawAccess access = HidrawAccess::read_write);

// The message for a node that cannot be opened, from its errno: EACCES names the udev rule.
std::string hidraw_open_error(const std::string& path, int err);

}  // namespace vergence::devices::hid
