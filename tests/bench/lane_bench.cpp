// The virtual hardware lane's benchmarks (docs/PERFORMANCE.md), run inside the lane:
//   sims/vm/vergence-vm --rw build/release -- build/release/tests/bench/lane_bench [hid|usb] [seconds]
// For HID, a gadget on dummy_hcd (usbhid polls it every 1 ms) and a peer writing a report
// every millisecond into /dev/hidg0; for USB, the wired Xbox 360 pad served through
// FunctionFS, read by the libusb driver. Each report carries a sequence number (in its first
// two axes); the hub's reader thread decodes it, the main thread updates the hub in a loop,
// and a sample listener notes when each report's raw sample is drained. Reported: reports
// sent and seen, lost (sequence gaps), the rate sustained, and the latency from the peer's
// write returning (HID) or the host taking the report (USB), on the same clock, to the
// channel update: median and p99. Under TCG every figure is an upper bound.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "devices/hid/hid_drivers.h"
#include "devices/hid/hidraw_source.h"
#include "devices/hub.h"
#include "devices/usb/libusb_source.h"
#include "devices/usb/xbox360_driver.h"
#include "runtime/frame_stats.h"
#include "sims/devices/hid_gadget_peer.h"
#include "sims/devices/simulated_controller.h"
#include "sims/devices/usb_gadget.h"
#include "sims/devices/xbox360_peer.h"

using namespace vergence;

namespace {

struct Figures {
    std::size_t sent = 0, seen = 0, lost = 0;
    double seconds = 0;
    std::vector<double> latency_us;
    Time first_seen = 0, last_seen = 0;
};

void print(const char* what, const Figures& r) {
    const auto p = runtime::percentiles(r.latency_us);
    std::printf(
        "%s: %zu reports sent, %zu seen, %zu lost; %.1f reports/s sustained (first to last seen; %.1f s in all); "
        "latency median %.0f us, p99 %.0f us\n",
        what, r.sent, r.seen, r.lost,
        r.seen > 1 ? static_cast<double>(r.seen - 1) / to_seconds(r.last_seen - r.first_seen) : 0.0, r.seconds,
        p.median, p.p99);
}

// Sequence numbers: HID in the simulated pad's x (low 16 bits) and y (high 16); USB in the
// Xbox pad's left stick.
std::uint32_t hid_sequence(const devices::Sample& s) {
    return static_cast<std::uint32_t>(s.raw.bytes[0] | s.raw.bytes[1] << 8 | s.raw.bytes[2] << 16 |
                                      s.raw.bytes[3] << 24);
}
std::uint32_t usb_sequence(const devices::Sample& s) {
    return static_cast<std::uint32_t>(s.raw.bytes[6] | s.raw.bytes[7] << 8 | s.raw.bytes[8] << 16 |
                                      s.raw.bytes[9] << 24);
}

template <class Seq>
Figures measure(devices::DeviceHub& hub, Clock& clock, std::size_t n, Seq seq,
                const std::function<Time(std::uint32_t)>& sent_at, const std::function<std::size_t()>& sent_count) {
    Figures r;
    std::vector<bool> seen(n, false);
    std::uint32_t last = 0;
    bool first = true;
    hub.set_sample_listener([&](devices::DeviceHandle, const devices::Sample& s) {
        if (s.kind != devices::ChannelKind::raw) return;
        const std::uint32_t q = seq(s);
        if (q >= n || seen[q]) return;  // idle repeats (USB) or a report seen already
        seen[q] = true;
        ++r.seen;
        if (!first && q > last + 1) r.lost += q - last - 1;
        first = false;
        last = q;
        const Time now = clock.now();
        if (!r.first_seen) r.first_seen = now;
        r.last_seen = now;
        const Time t = sent_at(q);
        if (t) r.latency_us.push_back(static_cast<double>(now - t) / 1e3);
    });
    const Time t0 = clock.now();
    const Time end = t0 + static_cast<Duration>(n) * kNanosPerMilli + 5 * kNanosPerSecond;
    while (clock.now() < end && r.seen < n) hub.update(clock.now());
    r.seconds = to_seconds(clock.now() - t0);
    r.sent = sent_count();
    hub.set_sample_listener({});
    return r;
}

void hid(std::size_t n) {
    SteadyClock clock;
    sims::UsbGadgetConfig c;
    c.name = "bench_pad";
    auto g = sims::UsbGadget::create(c);
    if (!g) return (void)std::printf("hid: %s\n", g.error().message.c_str());
    (void)(*g)->add_hid("usb0", sims::controller_descriptor(), 11);
    (void)(*g)->bind();
    devices::DeviceHub hub(clock, devices::DeviceHub::Mode::threaded);
    for (auto& d : devices::hid::hid_drivers()) hub.add_driver(std::move(d));
    devices::hid::HidrawSourceOptions o;
    o.wanted = [&](const devices::DeviceDescriptor& d) { return hub.has_driver(d); };
    hub.add_source(devices::hid::HidrawSource::create(clock, std::move(o)).value());
    while (hub.devices().empty()) hub.update(clock.now());
    std::vector<sims::RawHidReport> reports;
    for (std::size_t i = 0; i < n; ++i) {
        std::vector<std::uint8_t> b(11, 0);
        const auto q = static_cast<std::uint32_t>(i);
        for (int k = 0; k < 4; ++k) b[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(q >> (8 * k));
        b[8] = 0x08;
        reports.push_back({static_cast<Duration>(i) * kNanosPerMilli, std::move(b)});
    }
    sims::HidGadgetPeer peer((*g)->hidg_path("usb0").value(), reports, clock);
    (void)peer.start(clock.now() + 100 * kNanosPerMilli);
    const Figures r = measure(
        hub, clock, n, hid_sequence, [&](std::uint32_t q) { return peer.written()[q]; },
        [&] { return peer.count_written(); });
    peer.stop();
    print("hid (hidg -> usbhid -> hidraw -> hidapi -> hid-generic driver)", r);
}

void usb(std::size_t n) {
    SteadyClock clock;
    sims::UsbGadgetConfig c;
    c.name = "bench_xbox";
    c.vendor = devices::usb::kMicrosoftVendor;
    c.product = devices::usb::kXbox360Controller;
    auto g = sims::UsbGadget::create(c);
    if (!g) return (void)std::printf("usb: %s\n", g.error().message.c_str());
    (void)(*g)->add_ffs("benchxbox");
    auto peer = sims::Xbox360Peer::create("benchxbox", "/dev/ffs-benchxbox");
    if (!peer) return (void)std::printf("usb: %s\n", peer.error().message.c_str());
    (void)(*g)->bind();
    devices::DeviceHub hub(clock, devices::DeviceHub::Mode::threaded);
    hub.add_driver(std::make_unique<devices::usb::Xbox360Driver>());
    devices::usb::LibusbSourceOptions o;
    o.wanted = [&](const devices::DeviceDescriptor& d) { return hub.has_driver(d); };
    hub.add_source(devices::usb::LibusbSource::create(clock, std::move(o)).value());
    while (hub.devices().empty()) hub.update(clock.now());
    std::vector<sims::RawHidReport> reports;
    for (std::size_t i = 0; i < n; ++i) {
        const auto q = static_cast<std::uint32_t>(i);
        reports.push_back({static_cast<Duration>(i) * kNanosPerMilli,
                           sims::xbox360_report(static_cast<std::int16_t>(q & 0xFFFF),
                                                static_cast<std::int16_t>(q >> 16), 0, 0, 0, 0, 0, 0)});
    }
    (void)(*peer)->start(reports, clock, clock.now() + 100 * kNanosPerMilli);
    const Figures r = measure(
        hub, clock, n, usb_sequence, [&](std::uint32_t q) { return (*peer)->sent_time(q); },
        [&] { return (*peer)->reports_sent(); });
    (void)(*g)->unbind();
    peer->reset();
    print("usb (FunctionFS -> usbfs -> libusb -> xbox360 driver)", r);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> which;
    double seconds = 60;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "hid" || a == "usb") which.push_back(a);
        else seconds = std::stod(a);
    }
    if (which.empty()) which = {"hid", "usb"};
    const auto n = static_cast<std::size_t>(seconds * 1000);
    for (const std::string& w : which) (w == "hid" ? hid : usb)(n);
    return 0;
}
