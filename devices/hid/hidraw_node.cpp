#include "devices/hid/hidraw_node.h"

#include <fcntl.h>
#include <linux/hidraw.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/input_file.h"

namespace vergence::devices::hid {

std::string hidraw_open_error(const std::string& path, int err) {
    if (err == EACCES || err == EPERM)
        return path +
               ": permission denied; install the udev rule that lets the logged-in user open game "
               "controllers and trackers: sudo cp udev/70-vergence.rules /etc/udev/rules.d/ && sudo udevadm "
               "control --reload && sudo udevadm trigger (then unplug and replug the device)";
    if (err == ENOENT || err == ENODEV || err == ENXIO) return path + ": no such device (unplugged?)";
    if (err == EISDIR) return path + ": a directory, not a hidraw node (/dev/hidrawN)";
    return path + ": " + std::strerror(err);
}

namespace {

// A path that is not a character device is no hidraw node, whatever it holds; nor is a
// character device of another class. Said before opening it, since opening some devices
// does something (a FIFO waits for a writer, a serial port for its carrier).
Status check_node_type(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return Error{hidraw_open_error(path, errno)};
    if (!S_ISCHR(st.st_mode))
        return Error{path + ": " +
                     (S_ISREG(st.st_mode) ? std::string("a regular file") : describe_file_type(st.st_mode)) +
                     ", not a hidraw node (/dev/hidrawN)"};
    // The kernel links each character device's /sys/dev/char/MAJ:MIN to its device, whose
    // subsystem link names its class (Documentation/ABI/stable/sysfs-devices: /sys/dev).
    const std::string dev = std::to_string(major(st.st_rdev)) + ":" + std::to_string(minor(st.st_rdev));
    const std::string link = "/sys/dev/char/" + dev + "/subsystem";
    char target[4096];
    const ssize_t n = ::readlink(link.c_str(), target, sizeof target - 1);
    if (n < 0)
        return Error{path + ": a character device (" + dev + ") sysfs does not know (" + link + ": " +
                     std::strerror(errno) + "), so not a hidraw node (/dev/hidrawN)"};
    const std::string_view to(target, static_cast<std::size_t>(n));
    const std::string_view cls = to.substr(to.rfind('/') == std::string_view::npos ? 0 : to.rfind('/') + 1);
    if (cls != "hidraw")
        return Error{path + ": a character device of the " + std::string(cls) + " class (" + dev +
                     "), not a hidraw node (/dev/hidrawN)"};
    return {};
}

std::string not_hidraw(const std::string& path, int err) {
    if (err == ENOTTY || err == EINVAL)
        return path +
               ": a character device, but not a hidraw node (/dev/hidrawN): HIDIOCGRDESCSIZE: " + std::strerror(err);
    return path + ": HIDIOCGRDESCSIZE failed: " + std::strerror(err);
}

}  // namespace

Result<int> open_hidraw(const std::string& path, HidrawAccess access) {
    if (auto s = check_node_type(path); !s) return s.error();
    const int mode = access == HidrawAccess::read ? O_RDONLY : O_RDWR;
    const int fd = ::open(path.c_str(), mode | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) return Error{hidraw_open_error(path, errno)};
    return fd;
}

Status check_hidraw_node(const std::string& path, HidrawAccess access) {
    auto fd = open_hidraw(path, access);
    if (!fd) return fd.error();
    int size = 0;
    const int r = ioctl(*fd, HIDIOCGRDESCSIZE, &size);
    const int err = errno;
    ::close(*fd);
    if (r < 0) return Error{not_hidraw(path, err)};
    return {};
}

Result<HidrawNode> query_hidraw_fd(int fd, const std::string& path) {
    HidrawNode node;
    node.info.path = path;
    int size = 0;
    if (ioctl(fd, HIDIOCGRDESCSIZE, &size) < 0) return Error{not_hidraw(path, errno)};
    if (size < 0 || size > HID_MAX_DESCRIPTOR_SIZE)
        return Error{path + ": the kernel reports a descriptor of " + std::to_string(size) + " bytes"};
    hidraw_report_descriptor desc{};
    desc.size = static_cast<__u32>(size);
    if (ioctl(fd, HIDIOCGRDESC, &desc) < 0) return Error{path + ": HIDIOCGRDESC failed: " + std::strerror(errno)};
    node.descriptor.assign(desc.value, desc.value + desc.size);
    hidraw_devinfo info{};
    if (ioctl(fd, HIDIOCGRAWINFO, &info) == 0) {
        node.info.bus = static_cast<std::uint16_t>(info.bustype);
        node.info.vendor = static_cast<std::uint16_t>(info.vendor);
        node.info.product = static_cast<std::uint16_t>(info.product);
    }
    // Name and physical path are optional extras: a failure leaves them empty.
    char buf[256] = {};
    if (ioctl(fd, HIDIOCGRAWNAME(sizeof buf - 1), buf) > 0) node.info.name = buf;
    std::memset(buf, 0, sizeof buf);
    if (ioctl(fd, HIDIOCGRAWPHYS(sizeof buf - 1), buf) > 0) node.info.phys = buf;
    return node;
}

Result<HidrawNode> query_hidraw(const std::string& path) {
    auto fd = open_hidraw(path, HidrawAccess::read);
    if (!fd) return fd.error();
    auto r = query_hidraw_fd(*fd, path);
    ::close(*fd);
    return r;
}

}  // namespace vergence::devices::hid
