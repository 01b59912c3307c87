// The hub mirror (devices/mirror/hub_mirror.h). A worker hub fed the master's deltas through
// the wire format reads, frame by frame, as the master hub itself does (the reference): a
// pose tracker, two gamepads, a lab device with imu, raw and NaN samples and statuses, and
// hotplug (a device unplugged with a sample still in its ring, one that fails while read, one
// bound and lost within one update, a replug within one poll); also a master read by reader
// threads. And the format: bytes worked out by hand, every truncation, corrupted fields,
// exact round trips, the fuzz seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

#include "devices/hid/generic_driver.h"
#include "devices/hub.h"
#include "devices/mirror/hub_mirror.h"
#include "devices/pose_driver.h"
#include "sims/devices/simulated_controller.h"
#include "sims/devices/simulated_source.h"
#include "sims/devices/tracker_stream.h"
#include "tests/support/process.h"

namespace vergence::devices::mirror {
namespace {

// ---- exact comparison (NaN equals itself when its bits do) ---------------------------------

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same(const glm::dvec3& a, const glm::dvec3& b) { return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z); }
bool same(const Pose& a, const Pose& b) {
    return same(a.position, b.position) && same(a.orientation.w, b.orientation.w) &&
           same(a.orientation.x, b.orientation.x) && same(a.orientation.y, b.orientation.y) &&
           same(a.orientation.z, b.orientation.z) && same(a.linear_velocity, b.linear_velocity) &&
           same(a.angular_velocity, b.angular_velocity) && a.validity == b.validity;
}
bool same(const ImuReading& a, const ImuReading& b) {
    return same(a.accel_mps2, b.accel_mps2) && same(a.gyro_radps, b.gyro_radps) && same(a.mag_ut, b.mag_ut) &&
           a.valid == b.valid;
}
bool same(const Sample& a, const Sample& b) {
    return a.arrival == b.arrival && a.device_time == b.device_time && a.channel == b.channel && a.kind == b.kind &&
           same(a.value, b.value) && same(a.pose, b.pose) && same(a.imu, b.imu) && a.raw.size == b.raw.size &&
           a.raw.truncated == b.raw.truncated && a.raw.bytes == b.raw.bytes;
}
bool same(const std::optional<Sample>& a, const std::optional<Sample>& b) {
    return a.has_value() == b.has_value() && (!a || same(*a, *b));
}
bool same(const DeviceDescriptor& a, const DeviceDescriptor& b) {
    return a.path == b.path && a.serial == b.serial && a.name == b.name && a.role == b.role && a.source == b.source &&
           a.transport == b.transport && a.bus == b.bus && a.vendor == b.vendor && a.product == b.product &&
           a.usage_page == b.usage_page && a.usage == b.usage && a.interface_class == b.interface_class &&
           a.interface_subclass == b.interface_subclass && a.interface_protocol == b.interface_protocol &&
           a.interface_number == b.interface_number;
}
bool same(const std::vector<ChannelInfo>& a, const std::vector<ChannelInfo>& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const ChannelInfo& x, const ChannelInfo& y) {
        return x.kind == y.kind && x.name == y.name && x.unit == y.unit && same(x.min, y.min) && same(x.max, y.max);
    });
}
bool same(const PoseSample& a, const PoseSample& b) {
    return a.time == b.time && a.origin == b.origin && same(a.pose, b.pose);
}

// ---- a lab's own device ---------------------------------------------------------------------

constexpr Duration kTick = 4 * kNanosPerMilli;
constexpr Duration kFrame = 5 * kNanosPerMilli;

// An IMU, raw frames, a dial (NaN every seventh tick: devices do send NaN), a trigger, a wand
// pose stamped by the device 1 ms before it arrives, a hat; "warming up" for its first three
// ticks and "stale: no frames" for ticks 20 to 25; an output "pulse" that comes back at once
// as a dial sample (so a sample can wait in the ring between updates); and a failure after
// `fail_after` ticks when that is not negative. Read every 4 ms of the clock.
class LabDevice final : public Device {
public:
    LabDevice(const DeviceDescriptor& d, Clock& clock, int fail_after)
        : Device(d, "lab",
                 {{ChannelKind::imu, "imu", "m/s^2, rad/s, uT", 0, 0},
                  {ChannelKind::raw, "frame", "", 0, 0},
                  {ChannelKind::axis, "dial", "", -1, 1},
                  {ChannelKind::button, "trigger", "", 0, 1},
                  {ChannelKind::pose, "wand", "m", 0, 0},
                  {ChannelKind::axis, "hat x", "", -1, 1}}),
          clock_(clock), next_(clock.now()), fail_after_(fail_after) {
        static constexpr GamepadBinding kTable[] = {
            {"a", "trigger"}, {"dpleft", "hat x", -1}, {"dpright", "hat x", 1}, {"leftx", "dial"}};
        set_gamepad(kTable);
    }

    Result<bool> read_input(Duration) override {
        if (fail_after_ >= 0 && ticks_ >= fail_after_) return Error{"lab device lost"};
        if (next_ > clock_.now()) return false;
        tick(next_);
        next_ += kTick;
        ++ticks_;
        return true;
    }

    std::vector<ChannelInfo> outputs() const override { return {{ChannelKind::axis, "pulse", "", -1, 1}}; }
    Status set_output(std::string_view name, double v) override {
        if (name != "pulse") return Device::set_output(name, v);
        Sample s;
        s.channel = 2;
        s.arrival = clock_.now();
        s.value = v;
        emit(s);
        return {};
    }

private:
    void tick(Time t) {
        const int k = ticks_;
        set_status(k < 3 ? "warming up" : k >= 20 && k < 26 ? "stale: no frames" : "");
        Sample imu;
        imu.kind = ChannelKind::imu;
        imu.channel = 0;
        imu.arrival = t;
        imu.imu.accel_mps2 = {0.1 * k, 9.81, -0.2};
        imu.imu.gyro_radps = {0.01 * k, -0.02, 0.5};
        imu.imu.mag_ut = {20.0, -5.0 * k, 41.0};
        imu.imu.valid = k % 2 ? 3 : 7;
        emit(imu);
        std::vector<std::uint8_t> frame;
        for (int i = 0; i < 5 + k % 4; ++i) frame.push_back(static_cast<std::uint8_t>(k + i));
        if (k % 9 == 0) frame.resize(kMaxRawBytes + 3, 0xab);  // cut and flagged
        emit(raw_sample(1, t, frame));
        Sample dial;
        dial.channel = 2;
        dial.arrival = t;
        dial.value = k % 7 == 3 ? std::nan("") : std::sin(0.3 * k);
        emit(dial);
        emit_value(3, k % 5 < 2 ? 1.0 : 0.0, t);
        Sample wand;
        wand.kind = ChannelKind::pose;
        wand.channel = 4;
        wand.arrival = t;
        wand.device_time = t - kNanosPerMilli;
        wand.pose.position = {0.01 * k, 1.2, -0.3};
        wand.pose.orientation = glm::angleAxis(0.05 * k, glm::dvec3(0, 1, 0));
        wand.pose.linear_velocity = {2.5, 0, 0};
        wand.pose.validity = kPositionValid | kOrientationValid | kLinearVelocityValid;
        emit(wand);
        emit_value(5, static_cast<double>((k / 4) % 3 - 1), t);
    }

    Clock& clock_;
    Time next_;
    int ticks_ = 0, fail_after_;
};

// Takes USB devices of vendor 0x1234; the product says when the device fails (2: after its
// first tick, so within the update that binds it; 3: after twelve ticks; else never).
class LabDriver final : public Driver {
public:
    explicit LabDriver(Clock& clock) : clock_(clock) {}
    std::string_view name() const override { return "lab"; }
    std::vector<ProbeKey> probes() const override {
        ProbeKey k;
        k.transport = TransportKind::usb;
        k.vendor = 0x1234;
        return {k};
    }
    Result<std::unique_ptr<Device>> open(const DeviceDescriptor& d, Transport) override {
        const int fail_after = d.product == 2 ? 1 : d.product == 3 ? 12 : -1;
        return std::unique_ptr<Device>(std::make_unique<LabDevice>(d, clock_, fail_after));
    }

private:
    Clock& clock_;
};

DeviceDescriptor lab_descriptor(const std::string& path, const std::string& role, std::uint16_t product) {
    DeviceDescriptor d;
    d.path = path;
    d.serial = "LAB-" + std::to_string(product);
    d.name = "Lab wand";
    d.role = role;
    d.transport = TransportKind::usb;
    d.bus = 3;
    d.vendor = 0x1234;
    d.product = product;
    d.interface_class = 0xff;
    d.interface_number = 2;
    return d;
}

DeviceDescriptor tracker_descriptor() {
    DeviceDescriptor d;
    d.path = "sim:head";
    d.name = "Orbiting head";
    d.role = "head";
    d.transport = TransportKind::pose;
    return d;
}

sims::SimulatedSource::Opener tracker_opener(Clock& clock, double rate_hz) {
    return [&clock, rate_hz]() -> Result<Transport> {
        Transport t;
        sims::OrbitMotion orbit;
        orbit.period_s = 2;
        t.pose = std::make_unique<sims::TrackerStream>("head", sims::SimulatedTracker::orbit(orbit), rate_hz, clock, 0);
        return t;
    };
}

DeviceDescriptor pad_descriptor(const std::string& path) {
    DeviceDescriptor d;
    d.path = path;
    d.serial = path == "sim:controller" ? "sim-0001" : "sim-0002";
    d.name = "Vergence Simulated Gamepad";
    d.role = "controller";
    d.transport = TransportKind::hid;
    d.bus = 3;
    d.vendor = 0x1209;
    d.product = 0x0001;
    d.usage_page = 0x01;
    d.usage = 0x05;
    return d;
}

// The script starts again each time the pad is plugged in.
sims::SimulatedSource::Opener pad_opener(Clock& clock, const std::string& path, const std::string& script) {
    auto steps = sims::parse_controller_script(script);
    EXPECT_TRUE(steps) << steps.error().message;
    return [&clock, path, steps = steps ? *steps : std::vector<sims::HidStep>{}]() -> Result<Transport> {
        auto t = sims::SimulatedHidTransport::create(sims::controller_config(steps, path), clock, clock.now());
        if (!t) return t.error();
        Transport tr;
        tr.hid = std::move(*t);
        return tr;
    };
}

// ---- master against worker ------------------------------------------------------------------

void expect_same_history(const PoseHistory* m, const PoseHistory* w, Time t, const std::string& where) {
    ASSERT_EQ(m == nullptr, w == nullptr) << where;
    if (!m) return;
    ASSERT_EQ(m->size(), w->size()) << where;
    if (m->empty()) return;
    EXPECT_EQ(m->oldest(), w->oldest()) << where;
    EXPECT_EQ(m->newest(), w->newest()) << where;
    for (Time q : {t, t - 1, t - 5 * kNanosPerMilli / 2, t - 10 * kNanosPerMilli, t + 3 * kNanosPerMilli,
                   t + 200 * kNanosPerMilli, m->oldest(), m->oldest() - 1, m->newest()})
        EXPECT_TRUE(same(m->at(q), w->at(q))) << where << " at " << q;
}

void expect_same_proxy(const DeviceProxy& m, const DeviceProxy& w, Time t, const std::string& where) {
    EXPECT_EQ(m.connected(), w.connected()) << where;
    EXPECT_EQ(m.binds(), w.binds()) << where;
    EXPECT_TRUE(same(m.descriptor(), w.descriptor())) << where;
    EXPECT_TRUE(same(m.channels(), w.channels())) << where;
    EXPECT_EQ(m.status(), w.status()) << where;
    EXPECT_TRUE(m.gamepad() == w.gamepad()) << where;
    for (const ChannelInfo& c : m.channels()) {
        const std::string at = where + " channel " + c.name;
        EXPECT_TRUE(same(m.last(c.name), w.last(c.name))) << at;
        const auto ma = m.axis(c.name), wa = w.axis(c.name);
        EXPECT_TRUE(ma.has_value() == wa.has_value() && (!ma || same(*ma, *wa))) << at;
        EXPECT_EQ(m.button(c.name), w.button(c.name)) << at;
        if (c.kind == ChannelKind::pose) expect_same_history(m.poses(c.name), w.poses(c.name), t, at);
    }
    for (std::size_t i = 0; i < kGamepadButtons; ++i) {
        const auto b = static_cast<GamepadButton>(i);
        EXPECT_EQ(m.pressed(b), w.pressed(b)) << where << " " << gamepad_name(b);
        EXPECT_TRUE(same(m.last(b), w.last(b))) << where << " " << gamepad_name(b);
    }
    for (std::size_t i = 0; i < kGamepadAxes; ++i) {
        const auto a = static_cast<GamepadAxis>(i);
        EXPECT_TRUE(same(m.value(a), w.value(a))) << where << " " << gamepad_name(a);
        EXPECT_TRUE(same(m.last(a), w.last(a))) << where << " " << gamepad_name(a);
    }
    expect_same_history(m.poses(), w.poses(), t, where + " first pose channel");
}

// Every device (by path: the worker's handles are its own) with its channel state, and, where
// the master drains everything it reads (pumped), as many samples.
void expect_same_devices(const DeviceHub& master, const DeviceHub& worker, bool counts, const std::string& where) {
    const auto m = master.devices(), w = worker.devices();
    ASSERT_EQ(m.size(), w.size()) << where;
    for (const DeviceSummary& md : m) {
        const auto it = std::find_if(w.begin(), w.end(),
                                     [&](const DeviceSummary& wd) { return wd.descriptor.path == md.descriptor.path; });
        ASSERT_NE(it, w.end()) << where << " " << md.descriptor.path;
        const std::string at = where + " " + md.descriptor.path;
        EXPECT_TRUE(same(md.descriptor, it->descriptor)) << at;
        EXPECT_EQ(md.driver, it->driver) << at;
        EXPECT_TRUE(same(md.channels, it->channels)) << at;
        EXPECT_EQ(md.status, it->status) << at;
        EXPECT_TRUE(md.gamepad == it->gamepad) << at;
        if (counts) {
            EXPECT_EQ(md.samples, it->samples) << at;
        }
        const auto* ms = master.channel_state(md.handle);
        const auto* ws = worker.channel_state(it->handle);
        ASSERT_TRUE(ms && ws) << at;
        ASSERT_EQ(ms->size(), ws->size()) << at;
        for (std::size_t c = 0; c < ms->size(); ++c) EXPECT_TRUE(same((*ms)[c], (*ws)[c])) << at << " channel " << c;
    }
}

const std::vector<DeviceMatch> kMatches = {
    {"", "", "head"}, {"", "", "controller"}, {"sim:controller", "", ""}, {"sim:pad2", "", ""},     {"", "LAB-1", ""},
    {"", "", "lab"},  {"sim:flaky", "", ""},  {"", "", "fragile"},        {"sim:head", "", "head"}, {"", "", ""},
};

// A master and a worker hub, each frame's delta carried from one to the other as bytes.
struct Cluster {
    VirtualClock master_clock{0}, worker_clock{0};
    DeviceHub master{master_clock, DeviceHub::Mode::pumped};
    DeviceHub worker{worker_clock, DeviceHub::Mode::pumped};
    sims::SimulatedSource* sims = nullptr;
    HubRecorder recorder{master};
    MirrorSource& mirror = add_mirror(worker);
    std::vector<DeviceProxy*> master_proxies, worker_proxies;
    std::size_t bytes = 0;

    Cluster() {
        master.add_driver(std::make_unique<PoseStreamDriver>());
        master.add_driver(std::make_unique<hid::GenericDriver>());
        master.add_driver(std::make_unique<LabDriver>(master_clock));
        auto s = std::make_unique<sims::SimulatedSource>();
        sims = s.get();
        master.add_source(std::move(s));
        // Drivers of the worker's own, that would take the head and the pads were the
        // mirror's driver not more specific.
        worker.add_driver(std::make_unique<PoseStreamDriver>());
        worker.add_driver(std::make_unique<hid::GenericDriver>());
        for (const DeviceMatch& m : kMatches) add_proxies(m);
    }
    void add_proxies(const DeviceMatch& m) {
        master_proxies.push_back(&master.proxy(m));
        worker_proxies.push_back(&worker.proxy(m));
    }
    // One frame at t: the master's update, its delta through the wire, the worker's update.
    HubDelta frame(Time t) {
        master_clock.set(t);
        master.update(t);
        HubDelta delta = recorder.take();
        std::vector<std::uint8_t> wire;
        encode(delta, wire);
        bytes += wire.size();
        auto decoded = decode(wire);
        EXPECT_TRUE(decoded) << decoded.error().message;
        if (decoded) mirror.feed(*decoded);
        worker_clock.set(t);
        worker.update(t);
        return delta;
    }
    void expect_mirrored(Time t, bool counts, const std::string& where) {
        expect_same_devices(master, worker, counts, where);
        for (std::size_t i = 0; i < master_proxies.size(); ++i) {
            const DeviceMatch& m = master_proxies[i]->match();
            expect_same_proxy(
                *master_proxies[i], *worker_proxies[i], t,
                where + " proxy " + std::to_string(i) + " (" + m.path + "|" + m.serial + "|" + m.role + ")");
        }
        EXPECT_EQ(mirror.dropped(), 0u) << where;
    }
};

std::optional<DeviceHandle> handle_of(const DeviceHub& hub, const std::string& path) {
    for (const DeviceSummary& d : hub.devices())
        if (d.descriptor.path == path) return d.handle;
    return std::nullopt;
}

bool has_sample_of(const HubDelta& d, DeviceHandle h) {
    return std::any_of(d.samples.begin(), d.samples.end(), [h](const auto& s) { return s.first == h; });
}
bool lists(const std::vector<DeviceHandle>& v, DeviceHandle h) { return std::find(v.begin(), v.end(), h) != v.end(); }

TEST(HubMirror, AWorkerReadsAsTheMasterFrameByFrameThroughHotplug) {
    Cluster c;
    const std::string pad_script =
        "0.02 axis x 0.5\n0.05 press 1\n0.08 hat w\n0.1 release 1\n0.12 axis rz -1\n0.15 press 4\n0.2 hat ne\n"
        "0.3 axis y -0.75\n0.35 press 10\n0.4 hat centre\n0.45 release 4\n0.5 axis z 0.25\n";
    c.sims->add(tracker_descriptor(), tracker_opener(c.master_clock, 250));
    c.sims->add(pad_descriptor("sim:controller"), pad_opener(c.master_clock, "sim:controller", pad_script));
    c.sims->add(pad_descriptor("sim:pad2"),
                pad_opener(c.master_clock, "sim:pad2", "0.01 press 2\n0.1 axis x -1\n0.2 hat s\n"), false);
    c.sims->add(
        lab_descriptor("sim:lab", "lab", 1), [] { return Result<Transport>(Transport{}); }, false);
    c.sims->add(
        lab_descriptor("sim:flaky", "flaky", 2), [] { return Result<Transport>(Transport{}); }, false);
    c.sims->add(
        lab_descriptor("sim:fragile", "fragile", 3), [] { return Result<Transport>(Transport{}); }, false);

    bool lab_went_with_a_sample = false, flaky_came_and_went = false, fragile_failed = false, statuses = false;
    for (int f = 0; f < 160; ++f) {
        const Time t = f * kFrame;
        std::optional<DeviceHandle> lab;
        switch (f) {
            case 10: c.sims->plug("sim:lab"); break;
            case 25: c.sims->plug("sim:pad2"); break;
            case 30: c.sims->plug("sim:flaky"); break;
            case 40: c.sims->plug("sim:fragile"); break;
            case 50:  // made after their devices bound: they start empty
                c.add_proxies({"", "", "lab"});
                c.add_proxies({"sim:controller", "", ""});
                break;
            case 60:  // a pulse waits in the ring while the lab device is unplugged
                lab = handle_of(c.master, "sim:lab");
                ASSERT_TRUE(lab);
                ASSERT_TRUE(c.master.set_output(*lab, "pulse", 0.25));
                c.sims->unplug("sim:lab");
                break;
            case 70: c.sims->unplug("sim:controller"); break;
            case 80: c.sims->plug("sim:lab"); break;
            case 90:  // out and in again within one poll
                c.sims->unplug("sim:head");
                c.sims->plug("sim:head");
                break;
            case 100: c.sims->plug("sim:controller"); break;
            case 120: c.sims->unplug("sim:pad2"); break;
            default: break;
        }
        const HubDelta d = c.frame(t);
        c.expect_mirrored(t, true, "frame " + std::to_string(f));
        if (::testing::Test::HasFatalFailure()) return;

        // The scenario happened on the master as meant.
        if (lab) {
            ASSERT_TRUE(lists(d.removed, *lab));
            const auto pulse = std::find_if(d.samples.begin(), d.samples.end(),
                                            [&](const auto& s) { return s.first == *lab && s.second.channel == 2; });
            ASSERT_NE(pulse, d.samples.end());
            EXPECT_EQ(pulse->second.value, 0.25);
            lab_went_with_a_sample = true;
        }
        for (const MirroredDevice& m : d.added)
            if (m.descriptor.path == "sim:flaky" && lists(d.removed, m.handle) && has_sample_of(d, m.handle))
                flaky_came_and_went = true;
        if (f > 40 && f < 70 && !handle_of(c.master, "sim:fragile")) fragile_failed = true;
        statuses |= !d.statuses.empty();
    }
    EXPECT_TRUE(lab_went_with_a_sample);
    EXPECT_TRUE(flaky_came_and_went);
    EXPECT_TRUE(fragile_failed);
    EXPECT_TRUE(statuses);
    const DeviceProxy& head = *c.master_proxies[0];
    EXPECT_EQ(head.binds(), 2u);
    EXPECT_GT(head.poses()->size(), 100u);
    EXPECT_EQ(c.master_proxies[4]->binds(), 2u);  // the lab device by serial, plugged twice
    EXPECT_FALSE(c.master_proxies[3]->connected());  // pad2, unplugged at the end
    EXPECT_TRUE(c.master_proxies[2]->connected());  // the first pad, back
    EXPECT_FALSE(c.master_proxies[2]->gamepad().empty());
    EXPECT_EQ(c.mirror.dropped(), 0u);
}

// Reader threads on the master (a real clock): what a device's ring holds when it is
// unplugged is drained by the unbind, and the worker drains the same before its device goes.
TEST(HubMirror, AThreadedMasterUnpluggedWithSamplesInTheRing) {
    SteadyClock clock;
    DeviceHub master(clock, DeviceHub::Mode::threaded);
    master.add_driver(std::make_unique<PoseStreamDriver>());
    auto s = std::make_unique<sims::SimulatedSource>();
    sims::SimulatedSource* sims = s.get();
    master.add_source(std::move(s));
    sims->add(tracker_descriptor(), tracker_opener(clock, 2000));
    HubRecorder recorder(master);
    VirtualClock worker_clock{0};
    DeviceHub worker(worker_clock, DeviceHub::Mode::pumped);
    MirrorSource& mirror = add_mirror(worker);
    DeviceProxy& mh = master.proxy({"", "", "head"});
    DeviceProxy& wh = worker.proxy({"", "", "head"});
    int went_with_samples = 0;
    const auto frame = [&](const std::string& where) {
        const Time t = clock.now();
        master.update(t);
        const HubDelta d = recorder.take();
        std::vector<std::uint8_t> wire;
        encode(d, wire);
        auto decoded = decode(wire);
        ASSERT_TRUE(decoded) << decoded.error().message;
        mirror.feed(*decoded);
        worker_clock.set(t);
        worker.update(t);
        for (DeviceHandle h : d.removed) went_with_samples += has_sample_of(d, h);
        expect_same_devices(master, worker, false, where);
        expect_same_proxy(mh, wh, t, where);
    };
    for (int cycle = 0; cycle < 5; ++cycle) {
        const std::string where = "cycle " + std::to_string(cycle);
        frame(where + " plugged");
        ASSERT_TRUE(mh.connected());
        // Wait (up to 5 s on a loaded machine) until the reader has pushed a few poses that no
        // update drained yet.
        const std::uint64_t before = master.devices().at(0).samples;
        const Time limit = clock.now() + 5 * kNanosPerSecond;
        while (master.devices().at(0).samples < before + 4 && clock.now() < limit)
            clock.sleep_until(clock.now() + kNanosPerMilli);
        sims->unplug("sim:head");
        frame(where + " unplugged");
        ASSERT_FALSE(mh.connected());
        sims->plug("sim:head");
    }
    frame("at the end");
    EXPECT_EQ(mh.binds(), 6u);
    EXPECT_EQ(went_with_samples, 5);
    EXPECT_EQ(mirror.dropped(), 0u);
}

// ---- the format -----------------------------------------------------------------------------

std::vector<std::uint8_t> bytes_of(const HubDelta& d) {
    std::vector<std::uint8_t> out;
    encode(d, out);
    return out;
}

// Little-endian fixed-width fields and u16-prefixed strings, as hub_mirror.h lays them out.
TEST(HubDelta, BytesAsTheFormatSaysByHand) {
    HubDelta d;
    d.removed = {{0x01020304u, 5}};
    d.statuses = {{{7, 1}, "ok"}};
    const std::vector<std::uint8_t> expected = {
        'V', 'H', 'D', '1',  //
        1,   0,   0,   0,   4, 3, 2, 1, 5, 0, 0, 0,  // one removed: 0x01020304.5
        0,   0,   0,   0,  // none added
        1,   0,   0,   0,   7, 0, 0, 0, 1, 0, 0, 0, 2, 0, 'o', 'k',  // a status
        0,   0,   0,   0};  // no samples
    EXPECT_EQ(bytes_of(d), expected);

    // A sample with only a value: 1.0 is 0x3ff0000000000000; no device time is INT64_MIN.
    HubDelta v;
    Sample s;
    s.arrival = 0x0102;
    s.channel = 3;
    s.kind = ChannelKind::axis;
    s.value = 1.0;
    v.samples = {{{0, 0}, s}};
    const std::vector<std::uint8_t> sample = {'V', 'H', 'D', '1', 0, 0, 0,    0,    0, 0,
                                              0,   0,   0,   0,   0, 0, 1,    0,    0, 0,  // one sample
                                              0,   0,   0,   0,   0, 0, 0,    0,  // handle 0.0
                                              2,   1,   0,   0,   0, 0, 0,    0,  // arrival 0x0102
                                              0,   0,   0,   0,   0, 0, 0,    0x80,  // device time
                                              3,   0,   2,   1,  // channel 3, axis, parts: value
                                              0,   0,   0,   0,   0, 0, 0xf0, 0x3f};
    EXPECT_EQ(bytes_of(v), sample);
}

MirroredDevice lab_device() {
    MirroredDevice m;
    m.handle = {3, 9};
    m.descriptor = lab_descriptor("sim:lab", "lab", 1);
    m.descriptor.source = "sim";
    m.driver = "lab";
    m.channels = {{ChannelKind::imu, "imu", "m/s^2, rad/s, uT", 0, 0},
                  {ChannelKind::raw, "frame", "", 0, 0},
                  {ChannelKind::axis, "hat x", "", -1, 1},
                  {ChannelKind::button, "trigger", "", 0, 1}};
    static constexpr GamepadBinding kTable[] = {{"a", "trigger"}, {"dpleft", "hat x", -1}, {"dpright", "hat x", 1}};
    m.gamepad = GamepadLayout(kTable, m.channels);
    return m;
}

// Every part of a sample that can differ from a default one, with values no arithmetic makes.
std::vector<Sample> odd_samples() {
    Sample imu;
    imu.kind = ChannelKind::imu;
    imu.arrival = -5;
    imu.device_time = std::numeric_limits<Time>::max();
    imu.imu.accel_mps2 = {-0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::infinity()};
    imu.imu.gyro_radps = {1e300, -1e-300, 0.5};
    imu.imu.mag_ut = {std::bit_cast<double>(0x7ff8000000000123ull), std::nan(""), -std::nan("")};
    imu.imu.valid = 5;
    Sample raw;
    raw.kind = ChannelKind::raw;
    raw.channel = 1;
    raw.arrival = 123456789;
    raw.raw.size = 5;
    raw.raw.truncated = true;
    for (std::uint8_t i = 0; i < 5; ++i) raw.raw.bytes[i] = static_cast<std::uint8_t>(0xf0 + i);
    raw.raw.bytes[100] = 0x55;  // past the size: kept too
    raw.raw.bytes[127] = 0x01;
    raw.value = std::bit_cast<double>(0xfff0000000000001ull);  // a signalling NaN's bits
    Sample pose;
    pose.kind = ChannelKind::pose;
    pose.channel = 4;
    pose.device_time = 77;
    pose.pose.position = {1, 2, 3};
    pose.pose.orientation = {0.5, -0.5, 0.5, -0.5};
    pose.pose.angular_velocity = {0, 0, -0.0};
    pose.pose.validity = kPoseAllValid;
    Sample plain;  // every part at its default
    Sample button;
    button.kind = ChannelKind::button;
    button.channel = 3;
    button.value = -0.0;  // not the default's 0.0
    return {imu, raw, pose, plain, button};
}

HubDelta rich_delta() {
    HubDelta d;
    d.removed = {{1, 2}, {0, 7}};
    d.added = {lab_device()};
    d.statuses = {{{3, 9}, "stale: no frames"}, {{1, 2}, ""}};
    for (const Sample& s : odd_samples()) d.samples.emplace_back(DeviceHandle{3, 9}, s);
    return d;
}

TEST(HubDelta, ARoundTripIsExact) {
    const HubDelta d = rich_delta();
    auto back = decode(bytes_of(d));
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->removed, d.removed);
    ASSERT_EQ(back->added.size(), 1u);
    const MirroredDevice& m = back->added[0];
    EXPECT_EQ(m.handle, d.added[0].handle);
    EXPECT_TRUE(same(m.descriptor, d.added[0].descriptor));
    EXPECT_EQ(m.driver, "lab");
    EXPECT_TRUE(same(m.channels, d.added[0].channels));
    EXPECT_TRUE(m.gamepad == d.added[0].gamepad);
    EXPECT_EQ(m.gamepad.button(GamepadButton::dpright).channel, 2);
    EXPECT_EQ(m.gamepad.button(GamepadButton::dpright).sign, 1);
    EXPECT_EQ(back->statuses, d.statuses);
    ASSERT_EQ(back->samples.size(), d.samples.size());
    for (std::size_t i = 0; i < d.samples.size(); ++i) {
        EXPECT_EQ(back->samples[i].first, d.samples[i].first) << i;
        EXPECT_TRUE(same(back->samples[i].second, d.samples[i].second)) << i;
    }
    // The raw sample field by field: what a test of `same` alone could hide.
    const Sample& raw = back->samples[1].second;
    EXPECT_EQ(raw.raw.size, 5);
    EXPECT_TRUE(raw.raw.truncated);
    EXPECT_EQ(raw.raw.bytes[4], 0xf4);
    EXPECT_EQ(raw.raw.bytes[100], 0x55);
    EXPECT_EQ(raw.raw.bytes[127], 0x01);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(raw.value), 0xfff0000000000001ull);
    const Sample& imu = back->samples[0].second;
    EXPECT_EQ(imu.device_time, std::numeric_limits<Time>::max());
    EXPECT_EQ(std::bit_cast<std::uint64_t>(imu.imu.mag_ut.x), 0x7ff8000000000123ull);
    EXPECT_TRUE(std::signbit(imu.imu.accel_mps2.x));
    EXPECT_EQ(imu.imu.valid, 5);
    // A default sample takes the fixed 28 bytes and a parts byte of 0.
    HubDelta plain;
    plain.samples = {{{0, 0}, Sample{}}};
    EXPECT_EQ(bytes_of(plain).size(), 20u + 28u);
}

TEST(HubDelta, EveryTruncationAndAnOverlongInputFailCleanly) {
    const std::vector<std::uint8_t> whole = bytes_of(rich_delta());
    ASSERT_TRUE(decode(whole));
    for (std::size_t n = 0; n < whole.size(); ++n) {
        // A copy of exactly n bytes, so that a read past it is one past an allocation.
        const std::vector<std::uint8_t> cut(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
        const auto r = decode(cut);
        ASSERT_FALSE(r) << n;
        EXPECT_EQ(r.error().message.rfind("hub delta: byte ", 0), 0u) << r.error().message;
    }
    std::vector<std::uint8_t> longer = whole;
    longer.push_back(0);
    const auto r = decode(longer);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().message, "hub delta: byte " + std::to_string(whole.size()) + ": 1 bytes after the delta's end");
}

// One added device with empty strings and one channel: by the format, the transport is byte
// 30 (magic 4, two counts 8, handle 8, five string lengths 10), the channel count bytes 47-48,
// the channel's kind byte 49 and the gamepad's first control bytes 70-72.
TEST(HubDelta, CorruptedFieldsAreErrorsAtTheirOffsets) {
    HubDelta one;
    MirroredDevice m;
    m.handle = {0, 0};
    m.channels = {{ChannelKind::button, "", "", 0, 1}};
    const GamepadBinding table[] = {{"a", ""}};
    m.gamepad = GamepadLayout(table, m.channels);
    one.added = {m};
    const std::vector<std::uint8_t> good = bytes_of(one);
    ASSERT_TRUE(decode(good));
    ASSERT_EQ(good[30], 0);  // hid
    ASSERT_EQ(good[47], 1);  // one channel
    ASSERT_EQ(good[49], static_cast<std::uint8_t>(ChannelKind::button));
    ASSERT_EQ(good[70], 0);  // a is read from channel 0
    const auto error = [&](std::size_t at, std::uint8_t value) {
        std::vector<std::uint8_t> b = good;
        b[at] = value;
        const auto r = decode(b);
        return r ? std::string("decoded") : r.error().message;
    };
    EXPECT_EQ(error(30, 4), "hub delta: byte 30: transport 4 (0 hid .. 3 pose)");
    EXPECT_EQ(error(49, 5), "hub delta: byte 49: channel kind 5 (0 pose .. 4 raw)");
    EXPECT_EQ(error(70, 1), "hub delta: byte 70: gamepad channel 1 of a device with 1 channels");
    {
        std::vector<std::uint8_t> b = good;  // -2, little-endian
        b[70] = 0xfe;
        b[71] = 0xff;
        EXPECT_EQ(decode(b).error().message, "hub delta: byte 70: gamepad channel -2 of a device with 1 channels");
    }
    EXPECT_EQ(error(72, 2), "hub delta: byte 72: gamepad sign 2 (-1, 0 or 1)");
    {
        std::vector<std::uint8_t> b = good;  // 4097 channels, more than the format holds
        b[47] = 0x01;
        b[48] = 0x10;
        EXPECT_EQ(decode(b).error().message, "hub delta: byte 47: 4097 channels (at most 4096)");
    }
    {
        std::vector<std::uint8_t> b = good;  // a path of 5000 bytes (0x1388)
        b[20] = 0x88;
        b[21] = 0x13;
        EXPECT_EQ(decode(b).error().message, "hub delta: byte 20: a path of 5000 bytes (at most 4096)");
    }
    {
        std::vector<std::uint8_t> b = good;  // the same device added twice
        b[8] = 2;
        b.insert(b.end() - 8, good.begin() + 12, good.end() - 8);
        EXPECT_EQ(decode(b).error().message,
                  "hub delta: byte " + std::to_string(good.size() - 8) + ": device 0.0 added twice");
    }

    // A sample's kind is byte 46 and its parts byte 47 (four empty counts before the samples' 20).
    HubDelta sample;
    sample.samples = {{{0, 0}, Sample{}}};
    const std::vector<std::uint8_t> s = bytes_of(sample);
    ASSERT_EQ(s.size(), 48u);
    std::vector<std::uint8_t> b = s;
    b[46] = 5;
    EXPECT_EQ(decode(b).error().message, "hub delta: byte 46: channel kind 5 (0 pose .. 4 raw)");
    b = s;
    b[47] = 0x10;
    EXPECT_EQ(decode(b).error().message, "hub delta: byte 47: sample parts 16 (bits 1, 2, 4, 8)");
    b = s;
    b[0] = 'X';
    EXPECT_EQ(decode(b).error().message, "hub delta: byte 0: not a hub delta (no VHD1 magic number)");
    // A count the rest cannot hold is refused before anything is allocated for it.
    b = {'V', 'H', 'D', '1', 0xff, 0xff, 0xff, 0xff};
    EXPECT_EQ(decode(b).error().message,
              "hub delta: byte 4: 4294967295 removed devices need at least 34359738360 bytes, 0 left");
}

TEST(HubDelta, WhatTheFormatCannotHoldIsAProgrammingError) {
    HubDelta d;
    d.statuses = {{{0, 0}, std::string(4097, 'x')}};
    std::vector<std::uint8_t> out;
    EXPECT_THROW(encode(d, out), std::length_error);
    d.statuses[0].second.resize(4096);
    EXPECT_NO_THROW(encode(d, out));
}

// The fuzz target's seeds (tests/fuzz/seeds_hub_delta) are the encodings of these deltas;
// VERGENCE_WRITE_HUB_DELTA_SEEDS=1 writes them again after a change of the format.
TEST(HubDelta, TheFuzzSeedsAreEncodingsOfTheseDeltas) {
    HubDelta devices;
    devices.added = {lab_device()};
    MirroredDevice head;
    head.handle = {0, 0};
    head.descriptor = tracker_descriptor();
    head.driver = "pose-stream";
    head.channels = {{ChannelKind::pose, "head", "m", 0, 0}};
    devices.added.push_back(head);
    devices.statuses = {{{3, 9}, "warming up"}};
    Sample pose;
    pose.kind = ChannelKind::pose;
    pose.arrival = 1000;
    pose.device_time = 990;
    pose.pose.position = {0, 1.6, 0.65};
    pose.pose.validity = kPositionValid | kOrientationValid;
    devices.samples = {{{0, 0}, pose}};
    const std::pair<const char*, HubDelta> seeds[] = {
        {"empty", HubDelta{}}, {"devices_added", devices}, {"removed_raw_imu", rich_delta()}};
    const std::string dir = test::source_dir() + "/tests/fuzz/seeds_hub_delta/";
    const bool write = std::getenv("VERGENCE_WRITE_HUB_DELTA_SEEDS") != nullptr;
    for (const auto& [name, delta] : seeds) {
        const std::vector<std::uint8_t> b = bytes_of(delta);
        if (write)
            std::ofstream(dir + name, std::ios::binary)
                .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
        const std::string file = test::file_text(dir + name);
        EXPECT_EQ(file, std::string(b.begin(), b.end()))
            << dir << name << " is not this delta's encoding: run with VERGENCE_WRITE_HUB_DELTA_SEEDS=1";
        EXPECT_TRUE(decode(std::span(reinterpret_cast<const std::uint8_t*>(file.data()), file.size())));
    }
}

}  // namespace
}  // namespace vergence::devices::mirror
