#include "devices/can/socketcan.h"

// glibc's net/if.h before any linux/ header: both define the IFF_ flags.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

namespace vergence::devices::can {
namespace {

std::string errno_text(int e) { return std::strerror(e); }

std::string no_interface_hint(const std::string& iface) {
    return "no CAN interface " + iface +
           " (`ip link show` lists them; a virtual one for testing: `modprobe vcan && "
           "ip link add dev " +
           iface + " type vcan && ip link set up " + iface + "`)";
}

// Interface facts through ioctls on any socket: index, flags, hardware type, MTU.
struct InterfaceInfo {
    int index = 0;
    bool up = false, is_can = false;
    int mtu = 0;
};

std::optional<InterfaceInfo> interface_info(int sock, const std::string& iface) {
    ifreq ifr{};
    if (iface.size() >= sizeof ifr.ifr_name) return std::nullopt;
    std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1);
    InterfaceInfo info;
    if (ioctl(sock, SIOCGIFINDEX, &ifr) < 0) return std::nullopt;
    info.index = ifr.ifr_ifindex;
    if (ioctl(sock, SIOCGIFFLAGS, &ifr) == 0) info.up = (ifr.ifr_flags & IFF_UP) != 0;
    if (ioctl(sock, SIOCGIFHWADDR, &ifr) == 0) info.is_can = ifr.ifr_hwaddr.sa_family == ARPHRD_CAN;
    if (ioctl(sock, SIOCGIFMTU, &ifr) == 0) info.mtu = ifr.ifr_mtu;
    return info;
}

CanFrame from_kernel(const canfd_frame& k, bool fd) {
    CanFrame f;
    f.extended = (k.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (k.can_id & CAN_RTR_FLAG) != 0;
    f.error = (k.can_id & CAN_ERR_FLAG) != 0;
    f.id = k.can_id & (f.error ? CAN_ERR_MASK : f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.fd = fd;
    f.len = std::min<std::uint8_t>(k.len, fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN);
    if (fd) {
        f.brs = (k.flags & CANFD_BRS) != 0;
        f.esi = (k.flags & CANFD_ESI) != 0;
    } else if (f.len == CAN_MAX_DLEN && k.__res1 > CAN_MAX_DLEN && k.__res1 <= CAN_MAX_RAW_DLC) {
        f.len8_dlc = k.__res1;  // struct can_frame's len8_dlc shares canfd_frame's __res1
    }
    if (!f.rtr) std::memcpy(f.data.data(), k.data, f.len);
    return f;
}

}  // namespace

bool valid_interface_name(std::string_view name) {
    if (name.empty() || name.size() >= IFNAMSIZ || name == "." || name == "..") return false;
    for (char c : name)
        if (c == '/' || c == ':' || std::isspace(static_cast<unsigned char>(c))) return false;
    return true;
}

Result<std::unique_ptr<SocketCanTransport>> SocketCanTransport::open(const std::string& iface, Clock& clock,
                                                                     SocketCanOptions o) {
    if (!valid_interface_name(iface))
        return Error{"'" + iface + "' is not an interface name (" + kInterfaceNameRule +
                     "; `ip link show` lists them)"};
    const int s = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (s < 0) {
        const int e = errno;
        if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT)
            return Error{"this kernel has no CAN sockets (" + errno_text(e) +
                         "): load them with `modprobe can-raw`; for testing without hardware also `modprobe vcan`"};
        if (e == EPERM || e == EACCES)
            return Error{"permission denied opening a CAN socket for " + iface + " (" + errno_text(e) + ")"};
        return Error{"cannot open a CAN socket for " + iface + ": " + errno_text(e)};
    }
    auto fail = [&](std::string message) {
        ::close(s);
        return Error{std::move(message)};
    };
    const auto info = interface_info(s, iface);
    if (!info) return fail(no_interface_hint(iface));
    if (!info->is_can) return fail(iface + " is not a CAN interface");
    if (!info->up) return fail("CAN interface " + iface + " is down: `ip link set up " + iface + "`");
    const bool fd = o.fd && info->mtu == CANFD_MTU;
    const int on = 1, off = 0;
    if (fd && setsockopt(s, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) < 0)
        return fail("cannot enable CAN FD frames on " + iface + ": " + errno_text(errno));
    if (o.error_frames) {
        const can_err_mask_t all = CAN_ERR_MASK;
        if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all, sizeof all) < 0)
            return fail("cannot receive error frames on " + iface + ": " + errno_text(errno));
    }
    if (setsockopt(s, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, o.receive_own ? &on : &off, sizeof on) < 0)
        return fail("CAN_RAW_RECV_OWN_MSGS on " + iface + ": " + errno_text(errno));
    if (setsockopt(s, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0)
        return fail("SO_TIMESTAMP on " + iface + ": " + errno_text(errno));
    setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);  // drop counts; best effort
    // Past net.core.rmem_max only with CAP_NET_ADMIN (SO_RCVBUFFORCE); otherwise up to it.
    if (o.receive_buffer_bytes > 0 &&
        setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &o.receive_buffer_bytes, sizeof o.receive_buffer_bytes) < 0)
        setsockopt(s, SOL_SOCKET, SO_RCVBUF, &o.receive_buffer_bytes, sizeof o.receive_buffer_bytes);
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = info->index;
    if (bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
        const int e = errno;
        if (e == EPERM || e == EACCES)
            return fail("permission denied binding to " + iface + " (" + errno_text(e) + ")");
        if (e == ENODEV) return fail(no_interface_hint(iface));
        return fail("cannot bind to " + iface + ": " + errno_text(e));
    }
    return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(s, iface, info->index, fd, clock));
}

SocketCanTransport::~SocketCanTransport() { ::close(sock_); }

// Up to kBatch frames per system call (recvmmsg): at thousands of frames a second the
// calls, not the frames, are the cost (under emulation most of all).
Status SocketCanTransport::receive_batch(bool* got_any) {
    constexpr int kBatch = 32;
    struct Slot {
        canfd_frame frame;
        iovec iov;
        alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
    };
    static thread_local Slot slots[kBatch];
    mmsghdr msgs[kBatch] = {};
    for (int i = 0; i < kBatch; ++i) {
        slots[i].iov = {&slots[i].frame, sizeof(canfd_frame)};
        msgs[i].msg_hdr.msg_iov = &slots[i].iov;
        msgs[i].msg_hdr.msg_iovlen = 1;
        msgs[i].msg_hdr.msg_control = slots[i].control;
        msgs[i].msg_hdr.msg_controllen = sizeof slots[i].control;
    }
    *got_any = false;
    const int n = recvmmsg(sock_, msgs, kBatch, MSG_DONTWAIT, nullptr);
    if (n < 0) {
        const int e = errno;
        if (e == EAGAIN || e == EINTR) return {};
        // The kernel reports a bound interface that goes down (ENETDOWN) once, and keeps the
        // socket bound: traffic resumes when it comes back up. ENODEV: it is gone.
        if (e == ENETDOWN) return {};
        if (e == ENODEV) return Error{"CAN interface " + interface_ + " went away"};
        return Error{interface_ + ": read failed: " + errno_text(e)};
    }
    const Time now = clock_.now();
    for (int i = 0; i < n; ++i) {
        const unsigned got = msgs[i].msg_len;
        if (got != CAN_MTU && got != CANFD_MTU)
            return Error{interface_ + ": a read of " + std::to_string(got) +
                         " bytes is neither a CAN (16) nor a CAN FD (72) frame"};
        CanFrame f = from_kernel(slots[i].frame, got == CANFD_MTU);
        f.arrival = now;
        msghdr& msg = msgs[i].msg_hdr;
        for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
            if (c->cmsg_level != SOL_SOCKET) continue;
            if (c->cmsg_type == SO_TIMESTAMP) {
                timeval tv{};
                std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
                f.kernel_ns = static_cast<std::int64_t>(tv.tv_sec) * kNanosPerSecond + tv.tv_usec * 1000;
                // On the timeline: as long before now as the kernel stamp is before the wall
                // clock. The two clock reads are not one instant: keep arrivals in order.
                f.arrival = std::min(now, now - std::max<Duration>(0, realtime_age(f.kernel_ns)));
            } else if (c->cmsg_type == SO_RXQ_OVFL) {
                std::uint32_t dropped = 0;
                std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
                drops_.store(dropped, std::memory_order_relaxed);
            }
        }
        f.arrival = std::max(last_arrival_, f.arrival);
        last_arrival_ = f.arrival;
        pending_.push_back(f);
        received_.fetch_add(1, std::memory_order_relaxed);
    }
    *got_any = n > 0;
    return {};
}

Result<std::optional<CanFrame>> SocketCanTransport::read(Duration timeout) {
    auto pop = [&] {
        CanFrame f = pending_.front();
        pending_.pop_front();
        return std::optional<CanFrame>(f);
    };
    if (!pending_.empty()) return pop();
    // What is queued already, without waiting; poll only when there is nothing.
    bool got = false;
    if (Status s = receive_batch(&got); !s) return s.error();
    if (got) return pop();
    pollfd p{sock_, POLLIN, 0};
    const int ms = timeout <= 0 ? 0 : static_cast<int>((timeout + kNanosPerMilli - 1) / kNanosPerMilli);
    const int n = ::poll(&p, 1, ms);
    if (n < 0) {
        if (errno == EINTR) return std::optional<CanFrame>();
        return Error{interface_ + ": poll failed: " + errno_text(errno)};
    }
    if (n == 0) return std::optional<CanFrame>();
    if (Status s = receive_batch(&got); !s) return s.error();
    if (got) return pop();
    return std::optional<CanFrame>();
}

Status SocketCanTransport::write(const CanFrame& f) {
    if (f.fd && !fd_)
        return Error{interface_ + " does not take CAN FD frames: `ip link set " + interface_ + " mtu 72`"};
    // The kernel takes any FD length up to 64 (a controller pads it to the next DLC's length).
    if (f.len > (f.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN))
        return Error{interface_ + ": cannot send a frame of " + std::to_string(f.len) + " bytes"};
    canfd_frame k{};
    k.can_id = can_id_with_flags(f);
    k.len = f.len;
    if (f.fd) k.flags = static_cast<std::uint8_t>((f.brs ? CANFD_BRS : 0) | (f.esi ? CANFD_ESI : 0));
    else if (f.len == CAN_MAX_DLEN && f.len8_dlc > CAN_MAX_DLEN && f.len8_dlc <= CAN_MAX_RAW_DLC)
        k.__res1 = f.len8_dlc;  // len8_dlc: sent when the interface has CAN_CTRLMODE_CC_LEN8_DLC
    if (!f.rtr) std::memcpy(k.data, f.data.data(), f.len);
    const std::size_t size = f.fd ? CANFD_MTU : CAN_MTU;
    // Back-pressure: a full transmit queue says ENOBUFS (poll does not wait for room on CAN
    // sockets), so wait a little and retry, for up to 100 ms.
    for (int attempt = 0; attempt < 200; ++attempt) {
        const ssize_t n = ::send(sock_, &k, size, MSG_DONTWAIT);
        if (n == static_cast<ssize_t>(size)) {
            sent_.fetch_add(1, std::memory_order_relaxed);
            return {};
        }
        const int e = n < 0 ? errno : EIO;
        if (e == ENOBUFS || e == EAGAIN) {
            retries_.fetch_add(1, std::memory_order_relaxed);
            pollfd p{sock_, POLLOUT, 0};
            ::poll(&p, 1, 0);
            timespec ts{0, 500'000};
            nanosleep(&ts, nullptr);
            continue;
        }
        if (e == EINTR) continue;
        if (e == ENETDOWN)
            return Error{"CAN interface " + interface_ + " is down: `ip link set up " + interface_ + "`"};
        if (e == ENODEV || e == ENXIO) return Error{"CAN interface " + interface_ + " went away"};
        return Error{interface_ + ": send failed: " + errno_text(e)};
    }
    failures_.fetch_add(1, std::memory_order_relaxed);
    return Error{interface_ + ": transmit queue full for 100 ms (ENOBUFS); frame " + std::to_string(f.id) +
                 " not sent"};
}

Status SocketCanTransport::set_filters(std::span<const CanFilter> filters) {
    std::vector<can_filter> k;
    for (const CanFilter& f : filters) k.push_back({f.inverted ? (f.id | CAN_INV_FILTER) : f.id, f.mask});
    // No filters: everything (SocketCAN's default is one filter that passes all).
    if (k.empty()) k.push_back({0, 0});
    if (setsockopt(sock_, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(),
                   static_cast<socklen_t>(k.size() * sizeof(can_filter))) < 0)
        return Error{interface_ + ": cannot set " + std::to_string(k.size()) + " filters: " + errno_text(errno)};
    return {};
}

SocketCanCounters SocketCanTransport::counters() const {
    return {received_.load(), sent_.load(), retries_.load(), failures_.load(), drops_.load()};
}

int can_interface_up(const std::string& iface) {
    const int s = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (s < 0) return 0;
    const auto info = interface_info(s, iface);
    ::close(s);
    return info && info->up && info->is_can ? info->index : 0;
}

SocketCanSource::SocketCanSource(std::vector<DeviceDescriptor> devices, Clock& clock, SocketCanOptions options,
                                 Duration poll_interval)
    : clock_(clock), options_(options), interval_(poll_interval) {
    for (auto& d : devices) {
        d.transport = TransportKind::can;
        d.source = "socketcan";
        entries_.push_back({std::move(d), 0});
    }
}

std::vector<HotplugEvent> SocketCanSource::poll(Time now) {
    std::vector<HotplugEvent> out;
    if (checked_ && now < next_check_) return out;
    checked_ = true;
    next_check_ = now + interval_;
    for (Entry& e : entries_) {
        const int index = can_interface_up(e.device.path);
        if (index == e.ifindex) continue;
        if (e.ifindex) out.push_back({HotplugEvent::Kind::removed, e.device});
        if (index) out.push_back({HotplugEvent::Kind::added, e.device});
        e.ifindex = index;
    }
    return out;
}

Result<Transport> SocketCanSource::open(const DeviceDescriptor& d) {
    auto t = SocketCanTransport::open(d.path, clock_, options_);
    if (!t) return t.error();
    Transport tr;
    tr.can = std::move(*t);
    return tr;
}

}  // namespace vergence::devices::can
