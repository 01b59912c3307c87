#include "sims/devices/xbox360_peer.h"

#include <fcntl.h>
#include <linux/usb/ch9.h>
#include <linux/usb/functionfs.h>
#include <pthread.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace vergence::sims {
namespace {

// One interface, two interrupt endpoints of 32 bytes: at full speed every 1 ms, at high speed
// every 2^(4-1) microframes = 1 ms (the real pad polls IN every 4 ms; 1 ms lets the lane's
// benchmark run at 1 kHz).
struct __attribute__((packed)) Descriptors {
    usb_functionfs_descs_head_v2 header;
    __le32 fs_count, hs_count;
    struct __attribute__((packed)) Speed {
        usb_interface_descriptor intf;
        usb_endpoint_descriptor_no_audio in, out;
    } fs, hs;
};

Descriptors make_descriptors() {
    Descriptors d{};
    d.header.magic = FUNCTIONFS_DESCRIPTORS_MAGIC_V2;
    d.header.length = sizeof d;
    d.header.flags = FUNCTIONFS_HAS_FS_DESC | FUNCTIONFS_HAS_HS_DESC;
    d.fs_count = 3;
    d.hs_count = 3;
    for (auto* s : {&d.fs, &d.hs}) {
        s->intf.bLength = USB_DT_INTERFACE_SIZE;
        s->intf.bDescriptorType = USB_DT_INTERFACE;
        s->intf.bNumEndpoints = 2;
        s->intf.bInterfaceClass = 0xFF;
        s->intf.bInterfaceSubClass = 0x5D;
        s->intf.bInterfaceProtocol = 0x01;
        s->intf.iInterface = 1;
        s->in.bLength = s->out.bLength = USB_DT_ENDPOINT_SIZE;
        s->in.bDescriptorType = s->out.bDescriptorType = USB_DT_ENDPOINT;
        s->in.bEndpointAddress = 1 | USB_DIR_IN;
        s->out.bEndpointAddress = 2 | USB_DIR_OUT;
        s->in.bmAttributes = s->out.bmAttributes = USB_ENDPOINT_XFER_INT;
        s->in.wMaxPacketSize = s->out.wMaxPacketSize = 32;
    }
    d.fs.in.bInterval = d.fs.out.bInterval = 1;
    d.hs.in.bInterval = d.hs.out.bInterval = 4;
    return d;
}

constexpr char kInterfaceName[] = "Xbox 360 Controller";

struct __attribute__((packed)) Strings {
    usb_functionfs_strings_head header;
    __le16 lang;
    char name[sizeof kInterfaceName];
};

void no_op(int) {}

// A signal that interrupts blocking endpoint I/O (no SA_RESTART), to stop the threads.
void install_interrupt_signal() {
    struct sigaction sa {};
    sa.sa_handler = no_op;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGUSR2, &sa, nullptr);
}

void interrupt(std::thread& t) {
    if (t.joinable()) pthread_kill(t.native_handle(), SIGUSR2);
}

}  // namespace

std::vector<std::uint8_t> xbox360_report(std::int16_t lx, std::int16_t ly, std::int16_t rx, std::int16_t ry,
                                         std::uint8_t lt, std::uint8_t rt, std::uint8_t buttons_lo,
                                         std::uint8_t buttons_hi) {
    std::vector<std::uint8_t> r(20, 0);
    r[0] = 0x00;
    r[1] = 0x14;
    r[2] = buttons_lo;
    r[3] = buttons_hi;
    r[4] = lt;
    r[5] = rt;
    auto put = [&](std::size_t at, std::int16_t v) {
        r[at] = static_cast<std::uint8_t>(v);
        r[at + 1] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8);
    };
    put(6, lx);
    put(8, ly);
    put(10, rx);
    put(12, ry);
    return r;
}

Result<std::unique_ptr<Xbox360Peer>> Xbox360Peer::create(const std::string& instance, const std::string& dir) {
    install_interrupt_signal();
    if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) return Error{dir + ": " + std::strerror(errno)};
    if (::mount(instance.c_str(), dir.c_str(), "functionfs", 0, nullptr) != 0)
        return Error{"mounting functionfs " + instance + " at " + dir + ": " + std::strerror(errno) +
                     " (is the gadget's ffs." + instance + " function there?)"};
    const int ep0 = ::open((dir + "/ep0").c_str(), O_RDWR | O_CLOEXEC);
    if (ep0 < 0) {
        ::umount(dir.c_str());
        return Error{dir + "/ep0: " + std::strerror(errno)};
    }
    std::unique_ptr<Xbox360Peer> p(new Xbox360Peer(dir, ep0));
    const Descriptors d = make_descriptors();
    if (::write(ep0, &d, sizeof d) != static_cast<ssize_t>(sizeof d))
        return Error{"writing the FunctionFS descriptors: " + std::string(std::strerror(errno))};
    Strings s{};
    s.header.magic = FUNCTIONFS_STRINGS_MAGIC;
    s.header.length = sizeof s;
    s.header.str_count = 1;
    s.header.lang_count = 1;
    s.lang = 0x0409;
    std::memcpy(s.name, kInterfaceName, sizeof kInterfaceName);
    if (::write(ep0, &s, sizeof s) != static_cast<ssize_t>(sizeof s))
        return Error{"writing the FunctionFS strings: " + std::string(std::strerror(errno))};
    p->in_ = ::open((dir + "/ep1").c_str(), O_RDWR | O_CLOEXEC);
    p->out_ = ::open((dir + "/ep2").c_str(), O_RDWR | O_CLOEXEC);
    if (p->in_ < 0 || p->out_ < 0) return Error{dir + ": the endpoint files did not appear"};
    p->ep0_thread_ = std::thread([raw = p.get()] { raw->serve_ep0(); });
    return p;
}

void Xbox360Peer::serve_ep0() {
    usb_functionfs_event ev{};
    while (!stop_) {
        const ssize_t n = ::read(ep0_, &ev, sizeof ev);
        if (n < 0 && errno == EINTR) continue;
        if (n != static_cast<ssize_t>(sizeof ev)) break;
        switch (ev.type) {
            case FUNCTIONFS_ENABLE: enabled_ = true; break;
            case FUNCTIONFS_DISABLE:
            case FUNCTIONFS_UNBIND: enabled_ = false; break;
            case FUNCTIONFS_SETUP:
                // The pad answers no class or vendor requests here: stall them (a read for
                // an IN request, a write for an OUT one, stalls ep0).
                if (ev.u.setup.bRequestType & USB_DIR_IN) (void)!::read(ep0_, nullptr, 0);
                else (void)!::write(ep0_, nullptr, 0);
                break;
            default: break;
        }
    }
}

Status Xbox360Peer::start(std::vector<RawHidReport> reports, Clock& clock, Time epoch) {
    if (reports.empty()) return Error{"no reports to send"};
    reports_ = std::move(reports);
    in_thread_ = std::thread([this, &clock, epoch] { serve_in(clock, epoch); });
    out_thread_ = std::thread([this] { serve_out(); });
    return {};
}

void Xbox360Peer::serve_in(Clock& clock, Time epoch) {
    for (std::size_t i = 0; !stop_; ++i) {
        const bool scripted = i < reports_.size();
        const RawHidReport& r = scripted ? reports_[i] : reports_.back();
        if (scripted) clock.sleep_until(epoch + r.t);
        // A write completes when the host reads it; while unplugged it waits for the replug.
        const ssize_t n = ::write(in_, r.data.data(), r.data.size());
        if (n < 0) {
            if (errno == EINTR && stop_) return;
            --i;  // ESHUTDOWN (unplugged mid-transfer) or EINTR: send it again
            clock.sleep_until(clock.now() + kNanosPerMilli);
            continue;
        }
        if (scripted) {
            std::lock_guard lock(mutex_);
            sent_times_.push_back(clock.now());
            sent_.fetch_add(1);
        } else {
            clock.sleep_until(clock.now() + 4 * kNanosPerMilli);  // idle reports every 4 ms
        }
    }
}

void Xbox360Peer::serve_out() {
    std::vector<std::uint8_t> buf(64);
    while (!stop_) {
        const ssize_t n = ::read(out_, buf.data(), buf.size());
        if (n < 0) {
            if (stop_) return;
            ::usleep(1000);
            continue;
        }
        std::lock_guard lock(mutex_);
        received_.emplace_back(buf.begin(), buf.begin() + n);
    }
}

std::vector<Time> Xbox360Peer::sent_times() const {
    std::lock_guard lock(mutex_);
    return sent_times_;
}

Time Xbox360Peer::sent_time(std::size_t i) const {
    std::lock_guard lock(mutex_);
    return i < sent_times_.size() ? sent_times_[i] : 0;
}

std::vector<std::vector<std::uint8_t>> Xbox360Peer::received() const {
    std::lock_guard lock(mutex_);
    return received_;
}

void Xbox360Peer::stop() {
    stop_ = true;
    for (std::thread* t : {&in_thread_, &out_thread_, &ep0_thread_}) {
        while (t->joinable()) {
            interrupt(*t);
            // The thread leaves its blocking call with EINTR and sees stop_.
            for (int k = 0; k < 20 && t->joinable(); ++k) ::usleep(1000);
            if (t->joinable()) {
                interrupt(*t);
                t->join();
            }
        }
    }
}

Xbox360Peer::~Xbox360Peer() {
    stop();
    for (int fd : {in_, out_, ep0_})
        if (fd >= 0) ::close(fd);
    ::umount(dir_.c_str());
    ::rmdir(dir_.c_str());
}

}  // namespace vergence::sims
