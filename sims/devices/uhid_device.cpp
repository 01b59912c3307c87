#include "sims/devices/uhid_device.h"

#include <fcntl.h>
#include <linux/uhid.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace vergence::sims {
namespace {

Status send(int fd, const uhid_event& ev) {
    if (::write(fd, &ev, sizeof ev) != static_cast<ssize_t>(sizeof ev))
        return Error{std::string("/dev/uhid: write: ") + std::strerror(errno)};
    return {};
}

void copy_string(std::uint8_t* dst, std::size_t n, const std::string& s) {
    std::memset(dst, 0, n);
    std::memcpy(dst, s.data(), std::min(s.size(), n - 1));
}

}  // namespace

Result<std::unique_ptr<UhidDevice>> UhidDevice::create(const devices::HidDeviceInfo& info,
                                                       std::span<const std::uint8_t> descriptor,
                                                       std::map<std::uint8_t, std::vector<std::uint8_t>> features) {
    if (descriptor.size() > HID_MAX_DESCRIPTOR_SIZE)
        return Error{"the report descriptor is longer than " + std::to_string(HID_MAX_DESCRIPTOR_SIZE) + " bytes"};
    const int fd = ::open("/dev/uhid", O_RDWR | O_CLOEXEC);
    if (fd < 0) return Error{std::string("/dev/uhid: ") + std::strerror(errno) + " (modprobe uhid)"};
    auto ev = std::make_unique<uhid_event>();
    std::memset(ev.get(), 0, sizeof *ev);
    ev->type = UHID_CREATE2;
    copy_string(ev->u.create2.name, sizeof ev->u.create2.name, info.name);
    copy_string(ev->u.create2.phys, sizeof ev->u.create2.phys, info.phys);
    copy_string(ev->u.create2.uniq, sizeof ev->u.create2.uniq, info.serial);
    ev->u.create2.rd_size = static_cast<std::uint16_t>(descriptor.size());
    ev->u.create2.bus = info.bus;
    ev->u.create2.vendor = info.vendor;
    ev->u.create2.product = info.product;
    std::memcpy(ev->u.create2.rd_data, descriptor.data(), descriptor.size());
    if (auto s = send(fd, *ev); !s) {
        ::close(fd);
        return s.error();
    }
    return std::unique_ptr<UhidDevice>(new UhidDevice(fd, std::move(features)));
}

UhidDevice::UhidDevice(int fd, std::map<std::uint8_t, std::vector<std::uint8_t>> features)
    : fd_(fd), features_(std::move(features)) {
    thread_ = std::thread([this] { serve(); });
}

UhidDevice::~UhidDevice() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    uhid_event ev{};
    ev.type = UHID_DESTROY;
    (void)send(fd_, ev);
    ::close(fd_);
}

// The kernel's events: open and close of the device, and requests to answer.
void UhidDevice::serve() {
    auto ev = std::make_unique<uhid_event>();
    auto reply = std::make_unique<uhid_event>();
    while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) continue;
        if (::read(fd_, ev.get(), sizeof *ev) <= 0) continue;
        switch (ev->type) {
            case UHID_OPEN: opened_ = true; break;
            case UHID_CLOSE: opened_ = false; break;
            case UHID_GET_REPORT: {
                ++feature_requests_;
                std::memset(reply.get(), 0, sizeof *reply);
                reply->type = UHID_GET_REPORT_REPLY;
                reply->u.get_report_reply.id = ev->u.get_report.id;
                const auto it = features_.find(ev->u.get_report.rnum);
                if (it == features_.end() || ev->u.get_report.rtype != UHID_FEATURE_REPORT) {
                    reply->u.get_report_reply.err = EIO;
                } else {
                    const std::size_t n = std::min<std::size_t>(it->second.size(), UHID_DATA_MAX);
                    reply->u.get_report_reply.size = static_cast<std::uint16_t>(n);
                    std::memcpy(reply->u.get_report_reply.data, it->second.data(), n);
                }
                (void)send(fd_, *reply);
                break;
            }
            case UHID_SET_REPORT: {
                {
                    std::lock_guard lock(mutex_);
                    const auto& r = ev->u.set_report;
                    outputs_.emplace_back(r.data, r.data + std::min<std::size_t>(r.size, UHID_DATA_MAX));
                }
                std::memset(reply.get(), 0, sizeof *reply);
                reply->type = UHID_SET_REPORT_REPLY;
                reply->u.set_report_reply.id = ev->u.set_report.id;
                (void)send(fd_, *reply);
                break;
            }
            case UHID_OUTPUT: {
                std::lock_guard lock(mutex_);
                const auto& o = ev->u.output;
                outputs_.emplace_back(o.data, o.data + std::min<std::size_t>(o.size, UHID_DATA_MAX));
                break;
            }
            default: break;
        }
    }
}

Status UhidDevice::input(std::span<const std::uint8_t> report) {
    if (report.size() > UHID_DATA_MAX) return Error{"an input report longer than " + std::to_string(UHID_DATA_MAX)};
    uhid_event ev{};
    ev.type = UHID_INPUT2;
    ev.u.input2.size = static_cast<std::uint16_t>(report.size());
    std::memcpy(ev.u.input2.data, report.data(), report.size());
    return send(fd_, ev);
}

Status UhidDevice::play(const std::vector<devices::record::HidEvent>& events, Clock& clock, Time epoch) {
    for (const auto& e : events) {
        clock.sleep_until(epoch + e.t);
        if (auto s = input(e.data); !s) return s;
    }
    return {};
}

std::vector<std::vector<std::uint8_t>> UhidDevice::outputs() const {
    std::lock_guard lock(mutex_);
    return outputs_;
}

}  // namespace vergence::sims
