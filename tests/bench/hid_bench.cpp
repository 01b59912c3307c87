// The HID benchmarks of docs/PERFORMANCE.md:
//   decode   DualShock 4 input reports (report 0x01, 64 bytes: 6 axes, a hat, 14 buttons,
//            a counter, 2 trigger axes and 54 vendor bytes: 76 elements) through the compiled field table,
//            on one core: reports per second, median of 5 runs of 20 M reports
//   latency  a DualShock 4 behind a pipe (a kernel file descriptor, as hidraw is): a
//            writer thread sends a report every millisecond, the hub's reader thread reads
//            it through the DualShock 4 driver, and the main thread updates the hub in a
//            loop until the raw channel shows it. From the transport's read returning (the
//            report's arrival stamp) to the channel updated, and from the write to the
//            channel updated: median and p99 over 5000 reports, microseconds
//   hid_bench [decode|latency]...   (both by default)
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "devices/hid/report_decoder.h"
#include "devices/hid/sony_driver.h"
#include "devices/hub.h"
#include "runtime/frame_stats.h"
#include "tests/support/process.h"

using namespace vergence;

namespace {

std::vector<std::uint8_t> ds4_descriptor() {
    std::ifstream in(test::source_dir() + "/tests/data/hid/PS4ControllerUSB.rdesc.bin", std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

void decode() {
    const std::vector<std::uint8_t> bytes = ds4_descriptor();
    const auto desc = devices::hid::parse_report_descriptor(bytes).value();
    const devices::hid::ReportDecoder decoder(desc, devices::hid::ReportType::input);
    std::mt19937 rng(1);
    std::vector<std::vector<std::uint8_t>> reports(1024, std::vector<std::uint8_t>(64));
    for (auto& r : reports) {
        for (auto& b : r) b = static_cast<std::uint8_t>(rng());
        r[0] = 0x01;
    }
    std::vector<std::int64_t> values(decoder.max_values());
    const std::size_t elements = decoder.find(1)->value_count;
    SteadyClock clock;
    std::vector<double> rates;
    std::int64_t sink = 0;
    constexpr std::size_t kReports = 20'000'000;
    for (int run = 0; run < 5; ++run) {
        const Time t0 = clock.now();
        for (std::size_t i = 0; i < kReports; ++i) {
            decoder.decode(reports[i & 1023], values);
            sink += values[i % elements];
        }
        rates.push_back(static_cast<double>(kReports) / to_seconds(clock.now() - t0));
    }
    std::printf("decode: DualShock 4 report 0x01 (%zu elements): %.1f M reports/s (median of 5 runs; checksum %lld)\n",
                elements, runtime::percentiles(rates).median / 1e6, static_cast<long long>(sink & 0xFF));
}

// A DualShock 4 whose reports come through a pipe.
class PipeTransport final : public devices::HidTransport {
public:
    PipeTransport(int fd, Clock& clock, std::vector<std::uint8_t> descriptor) : fd_(fd), clock_(clock) {
        info_.path = "pipe:ds4";
        info_.vendor = devices::hid::kSonyVendor;
        info_.product = devices::hid::kDualShock4;
        descriptor_ = std::move(descriptor);
    }
    const devices::HidDeviceInfo& info() const override { return info_; }
    Result<std::vector<std::uint8_t>> report_descriptor() override { return descriptor_; }
    Result<std::optional<devices::HidReport>> read(Duration timeout) override {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(timeout / kNanosPerMilli)) <= 0) return std::optional<devices::HidReport>();
        devices::HidReport r;
        r.data.resize(64);
        const ssize_t n = ::read(fd_, r.data.data(), r.data.size());
        r.arrival = clock_.now();
        if (n <= 0) return Error{"pipe closed"};
        r.data.resize(static_cast<std::size_t>(n));
        return std::optional<devices::HidReport>(std::move(r));
    }
    Status write(std::span<const std::uint8_t>) override { return {}; }
    Result<std::vector<std::uint8_t>> get_feature(std::uint8_t id, std::size_t length) override {
        std::vector<std::uint8_t> b(length, 0);
        b[0] = id;
        return b;
    }
    Status set_feature(std::span<const std::uint8_t>) override { return {}; }

private:
    int fd_;
    Clock& clock_;
    devices::HidDeviceInfo info_;
    std::vector<std::uint8_t> descriptor_;
};

class PipeSource final : public devices::DeviceSource {
public:
    PipeSource(int fd, Clock& clock) : fd_(fd), clock_(clock) {}
    std::string_view name() const override { return "pipe"; }
    std::vector<devices::HotplugEvent> poll(Time) override {
        if (announced_) return {};
        announced_ = true;
        devices::DeviceDescriptor d;
        d.path = "pipe:ds4";
        d.transport = devices::TransportKind::hid;
        d.vendor = devices::hid::kSonyVendor;
        d.product = devices::hid::kDualShock4;
        return {{devices::HotplugEvent::Kind::added, d}};
    }
    Result<devices::Transport> open(const devices::DeviceDescriptor&) override {
        devices::Transport t;
        t.hid = std::make_unique<PipeTransport>(fd_, clock_, ds4_descriptor());
        return t;
    }

private:
    int fd_;
    Clock& clock_;
    bool announced_ = false;
};

void latency() {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;
    SteadyClock clock;
    devices::DeviceHub hub(clock, devices::DeviceHub::Mode::threaded);
    hub.add_driver(std::make_unique<devices::hid::DualShock4Driver>());
    hub.add_source(std::make_unique<PipeSource>(fds[0], clock));
    hub.update(clock.now());
    const auto list = hub.devices();
    if (list.empty()) {
        std::printf("latency: the DualShock 4 did not bind\n");
        return;
    }
    const devices::DeviceHandle h = list[0].handle;
    constexpr int kReports = 5000;
    std::vector<Time> written(kReports, 0);
    std::atomic<bool> done{false};
    std::thread writer([&] {
        std::vector<std::uint8_t> r(64, 0x80);
        r[0] = 0x01;
        Time next = clock.now();
        for (int i = 0; i < kReports; ++i) {
            next += kNanosPerMilli;
            clock.sleep_until(next);
            std::memcpy(&r[40], &i, sizeof i);  // a sequence number in the vendor bytes
            written[static_cast<std::size_t>(i)] = clock.now();
            if (::write(fds[1], r.data(), r.size()) != 64) break;
        }
        done = true;
    });
    std::vector<double> from_arrival, from_write;
    int last = -1;
    while (!done || last < kReports - 1) {
        hub.update(clock.now());
        const auto* state = hub.channel_state(h);
        if (!state || !(*state)[0]) continue;
        const devices::Sample& raw = *(*state)[0];
        int seq = 0;
        std::memcpy(&seq, &raw.raw.bytes[40], sizeof seq);
        if (seq == last) {
            if (done) break;
            continue;
        }
        const Time now = clock.now();
        last = seq;
        from_arrival.push_back(static_cast<double>(now - raw.arrival) / 1e3);
        from_write.push_back(static_cast<double>(now - written[static_cast<std::size_t>(seq)]) / 1e3);
    }
    writer.join();
    ::close(fds[1]);
    const auto a = runtime::percentiles(from_arrival), w = runtime::percentiles(from_write);
    std::printf(
        "latency: %zu reports seen; arrival -> channel median %.1f us, p99 %.1f us; "
        "write -> channel median %.1f us, p99 %.1f us\n",
        from_arrival.size(), a.median, a.p99, w.median, w.p99);
    ::close(fds[0]);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> which(argv + 1, argv + argc);
    if (which.empty()) which = {"decode", "latency"};
    for (const std::string& w : which) {
        if (w == "decode") decode();
        else if (w == "latency") latency();
        else {
            std::fprintf(stderr, "hid_bench: unknown benchmark '%s' (decode, latency)\n", w.c_str());
            return 2;
        }
    }
    return 0;
}
