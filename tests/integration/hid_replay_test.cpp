// A DualShock 4 session recorded from the device layer replays through the same driver and
// gives the same channel stream: every update's channel state (sticks, buttons, touch, IMU
// with device timestamps, the filter's orientation) equal bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "devices/hid/hid_drivers.h"
#include "devices/hid/sony_driver.h"
#include "devices/hub.h"
#include "devices/record/recorder.h"
#include "devices/replay/replay_source.h"
#include "sims/devices/simulated_hid.h"
#include "sims/devices/simulated_source.h"
#include "tests/support/process.h"

namespace vergence::devices {
namespace {

std::vector<std::uint8_t> ds4_descriptor() {
    std::ifstream in(test::source_dir() + "/tests/data/hid/PS4ControllerUSB.rdesc.bin", std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

// A second of a DualShock 4 at 250 Hz (its USB rate): the left stick circling, cross held
// for a while, a finger on the touchpad, the controller turning about its vertical axis.
std::vector<sims::RawHidReport> ds4_session() {
    std::vector<sims::RawHidReport> out;
    for (int i = 0; i < 250; ++i) {
        std::vector<std::uint8_t> b(64, 0);
        const double a = 2 * M_PI * i / 250.0;
        b[0] = 0x01;
        b[1] = static_cast<std::uint8_t>(128 + 120 * std::cos(a));
        b[2] = static_cast<std::uint8_t>(128 + 120 * std::sin(a));
        b[3] = b[4] = 128;
        b[5] = static_cast<std::uint8_t>(0x08 | (i >= 50 && i < 120 ? 0x20 : 0));
        b[8] = static_cast<std::uint8_t>(i);
        const std::uint16_t ts = static_cast<std::uint16_t>(i * 750);  // 4 ms of 16/3 us ticks
        std::memcpy(&b[10], &ts, 2);
        const std::int16_t yaw = static_cast<std::int16_t>(800 * std::sin(a)), ay = 8192;
        std::memcpy(&b[15], &yaw, 2);
        std::memcpy(&b[21], &ay, 2);
        b[30] = 0x08;
        b[33] = 1;
        b[35] = i < 200 ? 0x01 : 0x81;
        b[36] = static_cast<std::uint8_t>(i * 4);
        b[37] = 0x21;
        b[38] = 0x10;
        out.push_back({static_cast<Time>(i) * 4 * kNanosPerMilli + kNanosPerMilli, std::move(b)});
    }
    return out;
}

std::vector<std::uint8_t> calibration() {
    std::vector<std::uint8_t> b(37, 0);
    b[0] = 0x02;
    const std::int16_t v[] = {0,   0,   0,    8000,  -8000, 8000,  -8000, 8000, -8000,
                              540, 540, 8192, -8192, 8192,  -8192, 8192,  -8192};
    std::memcpy(&b[1], v, sizeof v);
    return b;
}

// A snapshot of every channel of every device after each update, as text that shows every
// bit (hex floats).
using Stream = std::vector<std::string>;

std::string snapshot(const DeviceHub& hub) {
    std::string s;
    char buf[256];
    for (const auto& d : hub.devices()) {
        const auto* state = hub.channel_state(d.handle);
        for (std::size_t i = 0; state && i < d.channels.size(); ++i) {
            if (!(*state)[i]) continue;
            const Sample& x = *(*state)[i];
            std::snprintf(buf, sizeof buf, "%s/%s t=%lld dt=%lld v=%a ", d.driver.c_str(), d.channels[i].name.c_str(),
                          static_cast<long long>(x.arrival), static_cast<long long>(x.device_time), x.value);
            s += buf;
            if (x.kind == ChannelKind::imu) {
                std::snprintf(buf, sizeof buf, "g=%a,%a,%a a=%a,%a,%a ", x.imu.gyro_radps.x, x.imu.gyro_radps.y,
                              x.imu.gyro_radps.z, x.imu.accel_mps2.x, x.imu.accel_mps2.y, x.imu.accel_mps2.z);
                s += buf;
            }
            if (x.kind == ChannelKind::pose) {
                std::snprintf(buf, sizeof buf, "q=%a,%a,%a,%a ", x.pose.orientation.w, x.pose.orientation.x,
                              x.pose.orientation.y, x.pose.orientation.z);
                s += buf;
            }
            if (x.kind == ChannelKind::raw)
                for (std::size_t k = 0; k < x.raw.size; ++k) s += std::to_string(x.raw.bytes[k]) + ",";
            s += "\n";
        }
    }
    return s;
}

// Updates every 11 ms (a frame loop at 90 Hz) for 1.1 s on a virtual clock.
Stream run(DeviceHub& hub, VirtualClock& clock) {
    Stream out;
    for (Time t = 0; t <= 1100 * kNanosPerMilli; t += 11 * kNanosPerMilli) {
        clock.set(t);
        hub.update(t);
        for (const std::string& m : hub.take_messages()) ADD_FAILURE() << m;
        out.push_back(snapshot(hub));
    }
    return out;
}

TEST(HidReplay, ARecordedDualShock4SessionReplaysTheSameChannelStream) {
    const std::string dir = test::scratch_dir("hid_replay_ds4");
    Stream live;
    {
        VirtualClock clock(0);
        DeviceHub hub(clock, DeviceHub::Mode::pumped);
        for (auto& d : hid::hid_drivers()) hub.add_driver(std::move(d));
        sims::SimulatedHidConfig cfg;
        cfg.info.path = "sim:ds4";
        cfg.info.name = "Sony Interactive Entertainment Wireless Controller";
        cfg.info.vendor = hid::kSonyVendor;
        cfg.info.product = hid::kDualShock4;
        cfg.descriptor = ds4_descriptor();
        cfg.raw_reports = ds4_session();
        cfg.features = {{0x02, calibration()}};
        auto src = std::make_unique<sims::SimulatedSource>();
        DeviceDescriptor d;
        d.path = cfg.info.path;
        d.name = cfg.info.name;
        d.role = "controller";
        d.transport = TransportKind::hid;
        d.bus = 3;
        d.vendor = cfg.info.vendor;
        d.product = cfg.info.product;
        src->add(d, [cfg, &clock]() -> Result<Transport> {
            Transport t;
            t.hid = std::move(sims::SimulatedHidTransport::create(cfg, clock, 0).value());
            return t;
        });
        hub.add_source(std::move(src));
        auto rec = record::SessionRecorder::create(dir, clock, 0, {"demo", "helicopter"});
        ASSERT_TRUE(rec) << rec.error().message;
        hub.set_tap(rec->get());
        live = run(hub, clock);
        ASSERT_TRUE((*rec)->finish(clock.now(), static_cast<std::int64_t>(live.size())));  // one update a frame
        ASSERT_EQ(hub.devices().size(), 1u);
        EXPECT_EQ(hub.devices()[0].driver, "sony-dualshock4");
    }
    Stream replayed;
    {
        VirtualClock clock(0);
        DeviceHub hub(clock, DeviceHub::Mode::pumped);
        for (auto& d : hid::hid_drivers()) hub.add_driver(std::move(d));
        auto src = replay::ReplaySource::open(dir, clock, 0);
        ASSERT_TRUE(src) << src.error().message;
        hub.add_source(std::move(*src));
        replayed = run(hub, clock);
        ASSERT_EQ(hub.devices().size(), 1u);
        EXPECT_EQ(hub.devices()[0].driver, "sony-dualshock4");
    }
    ASSERT_EQ(live.size(), replayed.size());
    std::size_t nonempty = 0;
    for (std::size_t i = 0; i < live.size(); ++i) {
        ASSERT_EQ(live[i], replayed[i]) << "update " << i;
        nonempty += !live[i].empty();
    }
    EXPECT_GT(nonempty, 90u);
    // The stream is the DualShock 4's: orientation and calibrated IMU are in it.
    EXPECT_NE(live.back().find("sony-dualshock4/orientation"), std::string::npos);
    EXPECT_NE(live.back().find("sony-dualshock4/imu"), std::string::npos);
}

}  // namespace
}  // namespace vergence::devices
