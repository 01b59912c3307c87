// A cluster's frame message (application/cluster_frame.h): its bytes as docs/FORMATS.md
// "Cluster frames" lays them out, a round trip of every field, and malformed messages refused
// with the byte offset.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "application/cluster_frame.h"
#include "tests/support/process.h"

namespace vergence::application {
namespace {

ClusterFrame full_frame() {
    ClusterFrame f;
    f.timing.index = 41;
    f.timing.slot = 42;
    f.timing.slot_open = 455'555'556;
    f.timing.display_time = 466'666'667;
    f.timing.dropped_slots = 1;
    f.timing.fixed_steps = 2;
    f.epoch = -5;
    f.steps = {{54, 450'000'000}, {55, 458'333'333}};
    f.step_dt_s = 1.0 / 120.0;
    f.keys = {runtime::Key::ipd_up, runtime::Key::quit};
    f.mouse = runtime::MouseState{12.5, 7.25, {640, 360}, true, false, true};
    devices::mirror::MirroredDevice pad;
    pad.handle = {3, 1};
    pad.descriptor.path = "sim:controller";
    pad.descriptor.role = "controller";
    pad.driver = "generic-hid";
    pad.channels = {{devices::ChannelKind::button, "button 1", "", 0, 1}};
    f.devices.added = {pad};
    devices::Sample s;
    s.kind = devices::ChannelKind::button;
    s.arrival = 460'000'000;
    s.value = 1;
    f.devices.samples = {{{3, 1}, s}};
    return f;
}

TEST(ClusterFrame, AnEndIsTheMagicTheFlagAndSevenLittleEndianCounts) {
    ClusterFrame f;
    f.end = true;
    f.counts = {3, 2, 0, 0, 0, 0x0102030405060708, 15};
    const std::vector<std::uint8_t> b = encode_cluster_frame(f);
    ASSERT_EQ(b.size(), 4u + 1u + 7u * 8u);
    EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "CVF1");
    EXPECT_EQ(b[4], 1);
    EXPECT_EQ(b[5], 3);  // frames, low byte first
    EXPECT_EQ(b[13], 2);  // fixed steps
    const std::size_t last = 5 + 5 * 8;  // last_display_time
    for (int i = 0; i < 8; ++i) EXPECT_EQ(b[last + i], 8 - i) << i;
    EXPECT_EQ(b[5 + 6 * 8], 15);  // the stop signal (SIGTERM)
    const auto back = decode_cluster_frame(b);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_TRUE(back->end);
    EXPECT_EQ(back->counts.frames, 3);
    EXPECT_EQ(back->counts.last_display_time, 0x0102030405060708);
    EXPECT_EQ(back->counts.stop_signal, 15);
    EXPECT_FALSE(back->counts.master_failed);
    // The master's run failed: the flag says so (2), the rest is the same.
    f.counts.master_failed = true;
    const std::vector<std::uint8_t> failed = encode_cluster_frame(f);
    EXPECT_EQ(failed[4], 2);
    const auto back_failed = decode_cluster_frame(failed);
    ASSERT_TRUE(back_failed);
    EXPECT_TRUE(back_failed->counts.master_failed);
    EXPECT_EQ(back_failed->counts.frames, 3);
}

TEST(ClusterFrame, EveryFieldComesBack) {
    const ClusterFrame f = full_frame();
    const auto back = decode_cluster_frame(encode_cluster_frame(f));
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_FALSE(back->end);
    EXPECT_EQ(back->timing.index, 41);
    EXPECT_EQ(back->timing.slot, 42);
    EXPECT_EQ(back->timing.slot_open, 455'555'556);
    EXPECT_EQ(back->timing.display_time, 466'666'667);
    EXPECT_EQ(back->timing.dropped_slots, 1);
    EXPECT_EQ(back->timing.fixed_steps, 2);
    EXPECT_EQ(back->epoch, -5);
    EXPECT_EQ(back->steps, f.steps);
    EXPECT_EQ(back->step_dt_s, 1.0 / 120.0);
    EXPECT_EQ(back->keys, f.keys);
    ASSERT_TRUE(back->mouse);
    EXPECT_EQ(back->mouse->x, 12.5);
    EXPECT_EQ(back->mouse->y, 7.25);
    EXPECT_EQ(back->mouse->window.width, 640);
    EXPECT_EQ(back->mouse->window.height, 360);
    EXPECT_TRUE(back->mouse->left);
    EXPECT_FALSE(back->mouse->right);
    EXPECT_TRUE(back->mouse->middle);
    ASSERT_EQ(back->devices.added.size(), 1u);
    EXPECT_EQ(back->devices.added[0].descriptor.role, "controller");
    ASSERT_EQ(back->devices.samples.size(), 1u);
    EXPECT_EQ(back->devices.samples[0].second.arrival, 460'000'000);
    EXPECT_EQ(back->devices.samples[0].second.value, 1);
}

TEST(ClusterFrame, MalformedMessagesAreRefusedWithTheirOffset) {
    const std::vector<std::uint8_t> good = encode_cluster_frame(full_frame());
    for (std::size_t n = 0; n < good.size(); ++n) {
        const auto r = decode_cluster_frame(std::span(good.data(), n));
        ASSERT_FALSE(r) << "a frame cut to " << n << " bytes was read";
        EXPECT_EQ(r.error().message.rfind("cluster frame: ", 0), 0u) << r.error().message;
    }
    auto with = [&](std::size_t at, std::uint8_t v) {
        std::vector<std::uint8_t> b = good;
        b.at(at) = v;
        return decode_cluster_frame(b);
    };
    EXPECT_FALSE(with(0, 'X'));  // magic
    EXPECT_FALSE(with(4, 3));  // end flag
    // The fixed step count (the sixth timing field) must be the steps listed.
    const std::size_t steps_field = 5 + 5 * 8;
    const auto r = with(steps_field, 3);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("fixed step count 3 for 2"), std::string::npos) << r.error().message;
    // A key past the last one.
    const std::size_t first_key = 5 + 7 * 8 + 8 + 4 + 2 * 16 + 4;
    EXPECT_FALSE(with(first_key, 200));
}

TEST(ClusterFrame, TheFuzzSeedsAreTheseFrames) {
    ClusterFrame end;
    end.end = true;
    end.counts.frames = 7;
    ClusterFrame quiet;
    quiet.timing.index = 1;
    const std::pair<const char*, ClusterFrame> seeds[] = {{"end", end}, {"quiet", quiet}, {"full", full_frame()}};
    const std::string dir = test::source_dir() + "/tests/fuzz/seeds_cluster_frame/";
    const bool write = std::getenv("VERGENCE_WRITE_CLUSTER_FRAME_SEEDS") != nullptr;
    for (const auto& [name, frame] : seeds) {
        const std::vector<std::uint8_t> b = encode_cluster_frame(frame);
        if (write)
            std::ofstream(dir + name, std::ios::binary)
                .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
        EXPECT_EQ(test::file_text(dir + name), std::string(b.begin(), b.end()))
            << dir << name << " is not this frame's encoding: run with VERGENCE_WRITE_CLUSTER_FRAME_SEEDS=1";
    }
}

}  // namespace
}  // namespace vergence::application
