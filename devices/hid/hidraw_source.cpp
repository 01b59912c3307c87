#include "devices/hid/hidraw_source.h"

#include <fcntl.h>
#include <hidapi/hidapi.h>
#include <libudev.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <mutex>

#include "devices/device_identity.h"
#include "devices/hid/hidraw_node.h"
#include "devices/hid/usages.h"

namespace vergence::devices::hid {
namespace {

constexpr std::size_t kMaxReportBytes = 16384;  // HID_MAX_BUFFER_SIZE

hid_device* as_dev(void* p) { return static_cast<hid_device*>(p); }

void init_hidapi() {
    static std::once_flag once;
    std::call_once(once, [] { hid_init(); });
}

std::string narrow(const wchar_t* w) {
    std::string out;
    if (!w) return out;
    for (; *w; ++w) {  // UTF-8
        const auto c = static_cast<std::uint32_t>(*w);
        if (c < 0x80) {
            out += static_cast<char>(c);
        } else if (c < 0x800) {
            out += static_cast<char>(0xC0 | c >> 6);
            out += static_cast<char>(0x80 | (c & 0x3F));
        } else if (c < 0x10000) {
            out += static_cast<char>(0xE0 | c >> 12);
            out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (c & 0x3F));
        } else {
            out += static_cast<char>(0xF0 | c >> 18);
            out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
            out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (c & 0x3F));
        }
    }
    return out;
}

// hidapi's bus types as Linux BUS_* numbers (linux/input.h).
std::uint16_t linux_bus(hid_bus_type b) {
    switch (b) {
        case HID_API_BUS_USB: return 0x03;
        case HID_API_BUS_BLUETOOTH: return 0x05;
        case HID_API_BUS_I2C: return 0x18;
        case HID_API_BUS_SPI: return 0x1C;
        default: return 0;
    }
}

bool controller_usage(std::uint16_t page, std::uint16_t usage) {
    return page == kPageGenericDesktop && (usage == 0x04 || usage == 0x05 || usage == 0x08);
}

}  // namespace

// ---- HidapiTransport ----------------------------------------------------------------------

HidapiTransport::HidapiTransport(void* dev, Clock& clock, HidDeviceInfo info, std::vector<std::uint8_t> descriptor)
    : dev_(dev), clock_(clock), info_(std::move(info)), descriptor_(std::move(descriptor)), buffer_(kMaxReportBytes) {}

HidapiTransport::~HidapiTransport() { hid_close(as_dev(dev_)); }

Result<std::unique_ptr<HidapiTransport>> HidapiTransport::open(const std::string& path, Clock& clock,
                                                               HidDeviceInfo info) {
    init_hidapi();
    // Our own descriptor first, with the access hidapi opens it with: its errno says why a
    // node cannot be opened (hidapi's error text does not), and its ioctls give the report
    // descriptor.
    auto fd = open_hidraw(path, HidrawAccess::read_write);
    if (!fd) return fd.error();
    auto node = query_hidraw_fd(*fd, path);
    ::close(*fd);
    if (!node) return node.error();
    hid_device* dev = hid_open_path(path.c_str());
    if (!dev) return Error{path + ": hidapi cannot open it: " + narrow(hid_error(nullptr))};
    info.path = path;
    if (info.name.empty()) info.name = node->info.name;
    if (info.phys.empty()) info.phys = node->info.phys;
    if (!info.vendor && !info.product) {
        info.vendor = node->info.vendor;
        info.product = node->info.product;
    }
    if (node->info.bus) info.bus = node->info.bus;
    return std::unique_ptr<HidapiTransport>(
        new HidapiTransport(dev, clock, std::move(info), std::move(node->descriptor)));
}

std::string HidapiTransport::error_text() const {
    const std::string e = narrow(hid_error(as_dev(dev_)));
    return e.empty() ? "hidapi error" : e;
}

Result<std::optional<HidReport>> HidapiTransport::read(Duration timeout) {
    const int ms = timeout <= 0
                       ? 0
                       : static_cast<int>(std::min<Duration>((timeout + kNanosPerMilli - 1) / kNanosPerMilli, 60'000));
    const int n = hid_read_timeout(as_dev(dev_), buffer_.data(), buffer_.size(), ms);
    if (n < 0) return Error{info_.path + ": " + error_text() + " (unplugged?)"};
    if (n == 0) return std::optional<HidReport>();
    HidReport r;
    r.arrival = clock_.now();
    r.data.assign(buffer_.begin(), buffer_.begin() + n);
    return std::optional<HidReport>(std::move(r));
}

Status HidapiTransport::write(std::span<const std::uint8_t> report) {
    if (hid_write(as_dev(dev_), report.data(), report.size()) < 0)
        return Error{info_.path + ": writing an output report: " + error_text()};
    return {};
}

Result<std::vector<std::uint8_t>> HidapiTransport::get_feature(std::uint8_t report_id, std::size_t length) {
    std::vector<std::uint8_t> buf(std::max<std::size_t>(length, 1), 0);
    buf[0] = report_id;
    const int n = hid_get_feature_report(as_dev(dev_), buf.data(), buf.size());
    if (n < 0) return Error{info_.path + ": reading feature report " + std::to_string(report_id) + ": " + error_text()};
    buf.resize(static_cast<std::size_t>(n));
    return buf;
}

Status HidapiTransport::set_feature(std::span<const std::uint8_t> report) {
    if (hid_send_feature_report(as_dev(dev_), report.data(), report.size()) < 0)
        return Error{info_.path + ": sending a feature report: " + error_text()};
    return {};
}

// ---- enumeration ----------------------------------------------------------------------------

std::vector<HidrawEntry> enumerate_hidraw() {
    init_hidapi();
    std::vector<HidrawEntry> out;
    hid_device_info* list = hid_enumerate(0, 0);
    for (hid_device_info* i = list; i; i = i->next) {
        if (!i->path) continue;
        auto same = std::find_if(out.begin(), out.end(), [&](const HidrawEntry& e) { return e.info.path == i->path; });
        if (same != out.end()) {
            // Another top-level collection of a device already listed: keep the game
            // controller's usage if this is it.
            if (!controller_usage(same->descriptor.usage_page, same->descriptor.usage) &&
                controller_usage(i->usage_page, i->usage)) {
                same->descriptor.usage_page = i->usage_page;
                same->descriptor.usage = i->usage;
            }
            continue;
        }
        HidrawEntry e;
        e.info.path = i->path;
        e.info.name = narrow(i->product_string);
        const std::string maker = narrow(i->manufacturer_string);
        if (!maker.empty() && e.info.name.find(maker) == std::string::npos) e.info.name = maker + " " + e.info.name;
        e.info.serial = narrow(i->serial_number);
        e.info.bus = linux_bus(i->bus_type);
        e.info.vendor = i->vendor_id;
        e.info.product = i->product_id;
        DeviceDescriptor& d = e.descriptor = hid_descriptor(e.info);
        d.source = "hidraw";
        d.usage_page = i->usage_page;
        d.usage = i->usage;
        out.push_back(std::move(e));
    }
    hid_free_enumeration(list);
    return out;
}

// ---- HidrawSource -----------------------------------------------------------------------------

Result<std::unique_ptr<HidrawSource>> HidrawSource::create(Clock& clock, HidrawSourceOptions options) {
    std::unique_ptr<HidrawSource> s(new HidrawSource(clock, std::move(options)));
    // The monitor listens before the first enumeration, so that nothing plugged in between
    // is missed.
    udev* u = udev_new();
    if (!u) return Error{"libudev: udev_new failed; hotplug of HID devices is unavailable"};
    s->udev_ = u;
    // udevd's events come after its rules ran (permissions set); without udevd (a container,
    // a minimal system) the kernel's own uevents are all there is.
    const bool udevd = ::access("/run/udev/control", F_OK) == 0;
    udev_monitor* m = udev_monitor_new_from_netlink(u, udevd ? "udev" : "kernel");
    if (m && udev_monitor_filter_add_match_subsystem_devtype(m, "hidraw", nullptr) >= 0 &&
        udev_monitor_enable_receiving(m) >= 0) {
        const int fd = udev_monitor_get_fd(m);
        ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
        s->monitor_ = m;
    } else if (m) {
        udev_monitor_unref(m);
    }
    return s;
}

HidrawSource::~HidrawSource() {
    opened_.clear();
    if (monitor_) udev_monitor_unref(static_cast<udev_monitor*>(monitor_));
    if (udev_) udev_unref(static_cast<udev*>(udev_));
}

void HidrawSource::consider(const HidrawEntry& e, Time now) {
    if (!options_.only_path.empty() && e.info.path != options_.only_path) return;
    if (present_.contains(e.info.path)) return;
    for (const Pending& p : pending_)
        if (p.entry.info.path == e.info.path) return;
    HidrawEntry entry = e;
    entry.descriptor.role = options_.role_of ? options_.role_of(entry.descriptor) : default_role(entry.descriptor);
    if (options_.wanted && !options_.wanted(entry.descriptor)) return;
    pending_.push_back({std::move(entry), 0, now, ""});
}

void HidrawSource::try_pending(Time now, std::vector<HotplugEvent>& events) {
    for (auto it = pending_.begin(); it != pending_.end();) {
        if (it->next_try > now) {
            ++it;
            continue;
        }
        auto t = HidapiTransport::open(it->entry.info.path, clock_, it->entry.info);
        ++it->tries;
        if (!t && it->tries < options_.retry_delays.size()) {
            it->last_error = t.error().message;
            it->next_try = now + options_.retry_delays[it->tries];
            ++it;
            continue;
        }
        // Opened, or out of tries: present it, and let the hub's open say what is wrong.
        DeviceDescriptor d = it->entry.descriptor;
        if (t) {
            const HidDeviceInfo& info = (*t)->info();
            if (d.name.empty()) d.name = info.name;
            d.bus = info.bus;
            opened_[d.path] = std::move(*t);
        }
        present_[d.path] = d;
        events.push_back({HotplugEvent::Kind::added, d});
        it = pending_.erase(it);
    }
}

void HidrawSource::read_monitor(Time now, std::vector<HotplugEvent>& events) {
    if (!monitor_) return;
    bool rescan = false;
    while (udev_device* dev = udev_monitor_receive_device(static_cast<udev_monitor*>(monitor_))) {
        const char* action = udev_device_get_action(dev);
        const char* node = udev_device_get_devnode(dev);
        const std::string path = node ? node : "";
        if (action && std::string_view(action) == "remove" && !path.empty()) {
            std::erase_if(pending_, [&](const Pending& p) { return p.entry.info.path == path; });
            opened_.erase(path);
            if (const auto it = present_.find(path); it != present_.end()) {
                events.push_back({HotplugEvent::Kind::removed, it->second});
                present_.erase(it);
            }
        } else if (action && std::string_view(action) == "add") {
            rescan = true;
        }
        udev_device_unref(dev);
    }
    if (rescan)
        for (const HidrawEntry& e : enumerate_hidraw()) consider(e, now);
}

std::vector<HotplugEvent> HidrawSource::poll(Time now) {
    std::vector<HotplugEvent> events;
    if (!enumerated_) {
        enumerated_ = true;
        for (const HidrawEntry& e : enumerate_hidraw()) consider(e, now);
    }
    read_monitor(now, events);
    try_pending(now, events);
    return events;
}

Result<Transport> HidrawSource::open(const DeviceDescriptor& d) {
    Transport t;
    if (auto it = opened_.find(d.path); it != opened_.end()) {
        t.hid = std::move(it->second);
        opened_.erase(it);
        return t;
    }
    auto h = HidapiTransport::open(d.path, clock_, hid_info(d));
    if (!h) return h.error();
    t.hid = std::move(*h);
    return t;
}

}  // namespace vergence::devices::hid
