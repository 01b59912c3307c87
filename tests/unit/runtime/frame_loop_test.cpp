#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "runtime/frame_loop.h"

namespace vergence::runtime {
namespace {

struct Recorder : FrameClient {
    std::vector<FrameTiming> frames;
    std::vector<Time> step_times;
    std::vector<Time> now_at_frame;
    Clock* clock = nullptr;
    Duration frame_cost = 0;  // how long each frame takes on a virtual clock
    void fixed_update(std::int64_t, Time t, double) override { step_times.push_back(t); }
    void frame(const FrameTiming& t) override {
        frames.push_back(t);
        now_at_frame.push_back(clock->now());
        if (frame_cost) static_cast<VirtualClock*>(clock)->advance(frame_cost);
    }
};

TEST(FrameLoop, VirtualDisplaySlotsAreExactlyOnePeriodApart) {
    VirtualClock clock(1'000);
    FrameLoopConfig cfg;  // 90 Hz display, 120 Hz updates
    cfg.frame_count = 900;
    FrameLoop loop(clock, cfg);
    Recorder r;
    r.clock = &clock;
    loop.run(r);
    ASSERT_EQ(r.frames.size(), 900u);
    for (std::size_t n = 0; n < r.frames.size(); ++n) {
        // Frame n is shown at slot n + 1: origin + round((n + 1) * 1e9 / 90).
        const Time expected = 1'000 + static_cast<Time>(std::llround((n + 1) * 1e9 / 90.0));
        ASSERT_EQ(r.frames[n].display_time, expected) << n;
        ASSERT_EQ(r.frames[n].dropped_slots, 0);
        // Rendering starts at the previous slot: the pose is predicted one period ahead.
        ASSERT_EQ(r.frames[n].slot_open, n == 0 ? 1'000 : r.frames[n - 1].display_time);
        ASSERT_EQ(r.now_at_frame[n], r.frames[n].slot_open);
        if (n > 0) {
            const Duration d = r.frames[n].display_time - r.frames[n - 1].display_time;
            ASSERT_TRUE(d == 11'111'111 || d == 11'111'112) << d;
        }
    }
    // Ten seconds of slots, exactly.
    EXPECT_EQ(r.frames.back().display_time - 1'000, 10'000'000'000);
    EXPECT_EQ(loop.late_frames(), 0);
}

// A display that paces the frames (OpenXR): its times are the frames', the previous frame's
// time opens the slot, and the steps due by that opening run (at 120 Hz, step k at
// round(k * 1e9 / 120) ns: 8.333 ms, 16.667 ms, 25 ms, ...), whatever the clock says.
struct Paced : Recorder {
    std::vector<Time> times;
    std::size_t next = 0;
    bool paced() const override { return true; }
    std::optional<Time> wait_frame() override {
        if (next >= times.size()) return std::nullopt;
        return times[next++];
    }
};

TEST(FrameLoop, APacedDisplaysTimesAreTheFramesAndTheStepsDueByThePreviousOneRun) {
    VirtualClock clock(0);
    FrameLoop loop(clock, FrameLoopConfig{}, 0);
    Paced p;
    p.clock = &clock;
    p.times = {10'000'000, 25'000'000, 26'000'000, 90'000'000};
    EXPECT_EQ(loop.run(p), LoopEnd::client);  // no more frames: the run ends
    ASSERT_EQ(p.frames.size(), 4u);
    const Time opens[] = {0, 10'000'000, 25'000'000, 26'000'000};
    for (std::size_t n = 0; n < 4; ++n) {
        EXPECT_EQ(p.frames[n].display_time, p.times[n]) << n;
        EXPECT_EQ(p.frames[n].slot_open, opens[n]) << n;
        EXPECT_EQ(p.now_at_frame[n], 0) << "the loop must not sleep: the display waited";
    }
    // Steps up to 0: none; up to 10 ms: step 1; up to 25 ms: steps 2 and 3 (25 ms exactly);
    // up to 26 ms: none more.
    EXPECT_EQ(p.frames[0].fixed_steps, 0);
    EXPECT_EQ(p.frames[1].fixed_steps, 1);
    EXPECT_EQ(p.frames[2].fixed_steps, 2);
    EXPECT_EQ(p.frames[3].fixed_steps, 0);
    EXPECT_EQ(p.step_times, (std::vector<Time>{8'333'333, 16'666'667, 25'000'000}));
    EXPECT_EQ(loop.last_display_time(), 90'000'000);
}

TEST(FrameLoop, APacedTimeThatDoesNotIncreaseIsMovedJustPastThePrevious) {
    VirtualClock clock(0);
    FrameLoop loop(clock, FrameLoopConfig{}, 0);
    Paced p;
    p.clock = &clock;
    p.times = {50, 40, 40};
    loop.run(p);
    ASSERT_EQ(p.frames.size(), 3u);
    EXPECT_EQ(p.frames[1].display_time, 51);
    EXPECT_EQ(p.frames[2].display_time, 52);
}

TEST(FrameLoop, FixedStepCountIsExact) {
    VirtualClock clock(0);
    FrameLoopConfig cfg;
    cfg.frame_count = 91;
    FrameLoop loop(clock, cfg);
    Recorder r;
    r.clock = &clock;
    loop.run(r);
    // Frame n runs at n/90 s and brings the simulation to it: floor(n * 120 / 90) steps.
    std::int64_t total = 0;
    for (std::size_t n = 0; n < r.frames.size(); ++n) {
        const std::int64_t due = (static_cast<std::int64_t>(n) * 4) / 3;
        total += r.frames[n].fixed_steps;
        ASSERT_EQ(total, due) << "after frame " << n;
    }
    EXPECT_EQ(loop.fixed_steps(), 120);  // frame 90 is at exactly one second
    ASSERT_EQ(r.step_times.size(), 120u);
    for (std::size_t s = 0; s < r.step_times.size(); ++s)
        EXPECT_EQ(r.step_times[s], std::llround((s + 1) * 1e9 / 120.0));
}

TEST(FrameLoop, SlowFramesDropSlotsAndClampTheStepBacklog) {
    VirtualClock clock(0);
    FrameLoopConfig cfg;
    cfg.frame_count = 2;
    cfg.max_steps_per_frame = 12;
    FrameLoop loop(clock, cfg);
    Recorder r;
    r.clock = &clock;
    r.frame_cost = kNanosPerSecond;  // each frame takes a whole second
    loop.run(r);
    // Frame 0 targets slot 1 and finishes at 1 s: late. Frame 1 starts at 1 s = slot 90, so
    // it targets slot 91; slots 2..90 are dropped. 120 steps are due; 12 run, 108 dropped.
    EXPECT_EQ(r.frames[1].slot, 91);
    EXPECT_EQ(r.frames[1].dropped_slots, 89);
    EXPECT_EQ(r.frames[1].fixed_steps, 12);
    EXPECT_EQ(loop.dropped_steps(), 108);
    EXPECT_EQ(loop.late_frames(), 2);
    // The steps that did run are the latest ones, up to now.
    EXPECT_EQ(r.step_times.back(), kNanosPerSecond);
}

TEST(FrameLoop, StopsWhenTheClientStops) {
    struct Stopper : Recorder {
        bool running() const override { return frames.size() < 5; }
    } r;
    VirtualClock clock;
    r.clock = &clock;
    FrameLoop loop(clock, FrameLoopConfig{});
    EXPECT_EQ(loop.run(r), LoopEnd::client);
    EXPECT_EQ(r.frames.size(), 5u);
}

// A stop request (a signal's flag) is asked between frames: the frame that was running when
// it came finishes, no other starts, and the run's end is that frame's display time.
TEST(FrameLoop, AStopRequestEndsTheRunBetweenFrames) {
    VirtualClock clock(0);
    FrameLoopConfig cfg;
    cfg.frame_count = 1000;
    FrameLoop loop(clock, cfg);
    Recorder r;
    r.clock = &clock;
    bool requested = false;
    struct Requester : Recorder {
        bool* flag = nullptr;
        void frame(const FrameTiming& t) override {
            Recorder::frame(t);
            if (frames.size() == 7) *flag = true;  // comes in while frame 6 renders
        }
    } q;
    q.clock = &clock;
    q.flag = &requested;
    EXPECT_EQ(loop.last_display_time(), 0);  // nothing shown yet
    EXPECT_EQ(loop.run(q, [&] { return requested; }), LoopEnd::stopped);
    ASSERT_EQ(q.frames.size(), 7u);
    EXPECT_EQ(loop.frames(), 7);
    // Frame 6 is shown at slot 7: 7/90 s.
    EXPECT_EQ(loop.last_display_time(), std::llround(7 * 1e9 / 90.0));
    // A request already there when the run starts runs no frame.
    FrameLoop again(clock, cfg);
    EXPECT_EQ(again.run(r, [] { return true; }), LoopEnd::stopped);
    EXPECT_TRUE(r.frames.empty());
    EXPECT_EQ(again.last_display_time(), again.origin());
    // Without a request the run ends at its count.
    cfg.frame_count = 3;
    FrameLoop counted(clock, cfg);
    EXPECT_EQ(counted.run(r, [] { return false; }), LoopEnd::frame_count);
    EXPECT_EQ(r.frames.size(), 3u);
}

// Slots count from the origin the loop is given, not from when it was built.
TEST(FrameLoop, SlotsCountFromTheGivenOrigin) {
    VirtualClock clock(5'000'000'000);
    FrameLoopConfig cfg;
    cfg.frame_count = 2;
    FrameLoop loop(clock, cfg, 4'000'000'000);
    EXPECT_EQ(loop.origin(), 4'000'000'000);
    EXPECT_EQ(loop.slot_time(90), 5'000'000'000);
    Recorder r;
    r.clock = &clock;
    loop.run(r);
    // At 5 s the slots up to 90 are past: the first frame is for slot 91.
    EXPECT_EQ(r.frames[0].slot, 91);
    EXPECT_EQ(r.frames[0].dropped_slots, 90);
}

// Rates whose grid a nanosecond timeline cannot hold are refused (1e-10 Hz: a period of 1e19
// ns, past what Time holds; the loop spun looking for a slot ahead), as are NaN and infinities.
TEST(FrameLoop, RefusesRatesItsGridCannotHold) {
    VirtualClock clock(0);
    for (const double rate : {1e-10, std::nan(""), std::numeric_limits<double>::infinity(), 0.0, -90.0, 1e10}) {
        FrameLoopConfig display, update;
        display.display_rate_hz = rate;
        update.update_rate_hz = rate;
        EXPECT_THROW(FrameLoop(clock, display), std::invalid_argument) << rate;
        EXPECT_THROW(FrameLoop(clock, update), std::invalid_argument) << rate;
    }
    FrameLoopConfig slowest;
    slowest.display_rate_hz = slowest.update_rate_hz = 1e-3;
    EXPECT_NO_THROW(FrameLoop(clock, slowest));
}

// A stall of a day at 1000 Hz: the next frame targets the first slot after it, found from the
// grid: 86,400,000 slots on, 86,399,999 of them dropped.
TEST(FrameLoop, AFrameAfterALongStallTargetsTheNextSlot) {
    VirtualClock clock(0);
    FrameLoopConfig cfg;
    cfg.display_rate_hz = 1000;
    cfg.update_rate_hz = 1000;
    cfg.frame_count = 2;
    FrameLoop loop(clock, cfg);
    Recorder r;
    r.clock = &clock;
    r.frame_cost = 86'400 * kNanosPerSecond;
    loop.run(r);
    ASSERT_EQ(r.frames.size(), 2u);
    // Frame 0 ends at 86400 s = slot 86,400,000 exactly; a slot at now is already past.
    EXPECT_EQ(r.frames[1].slot, 86'400'001);
    EXPECT_EQ(r.frames[1].dropped_slots, 86'400'001 - 2);
}

}  // namespace
}  // namespace vergence::runtime
