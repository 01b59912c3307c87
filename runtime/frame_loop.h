// The frame loop: fixed-step updates on one grid, frames paced to display slots on another.
// Display slot k is at origin + k / display_rate; frame n is rendered while slot k-1 is shown
// and is predicted to appear at slot k. Updates run at origin + s / update_rate for every s
// whose time has come, with a clamp against the spiral of death. Times come from the Clock
// the loop is given: a VirtualClock makes the loop deterministic and as fast as the machine.
// A run ends at its frame count, when the client stops running, or when a stop predicate
// (a signal's flag) says so between two frames, never inside one.
// A display that paces the frames itself (OpenXR's xrWaitFrame) replaces the display grid:
// the client's wait_frame gives each frame's predicted display time, the previous frame's
// display time is the slot's opening, and the fixed steps due by that opening run, so that the
// updates are a function of the display times alone (a replay of them updates the same).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>

#include "base/clock.h"

namespace vergence::runtime {

struct FrameLoopConfig {
    double update_rate_hz = 120.0;
    double display_rate_hz = 90.0;
    // At most this many fixed steps per frame; a backlog beyond it is dropped (and counted)
    // instead of making the next frame slower still.
    int max_steps_per_frame = 12;
    std::int64_t frame_count = 0;  // stop after this many frames; 0: until the client stops
};

struct FrameTiming {
    std::int64_t index = 0;  // frame number, from 0
    std::int64_t slot = 0;  // display slot the frame is for
    Time slot_open = 0;  // when the frame began (the previous slot's vsync)
    Time display_time = 0;  // predicted time the frame appears: latch poses here
    std::int64_t dropped_slots = 0;  // slots skipped before this frame because it was late
    int fixed_steps = 0;  // fixed updates run for this frame
};

// What the loop drives.
class FrameClient {
public:
    virtual ~FrameClient() = default;
    // One fixed update: step number s (from 1), at time t, dt seconds after the previous one.
    virtual void fixed_update(std::int64_t step, Time t, double dt_s) = 0;
    // Called when the frame's slot opens, before its fixed updates: drain devices here.
    virtual void begin_frame(const FrameTiming&) {}
    // Latch poses at timing.display_time, render, present.
    virtual void frame(const FrameTiming& timing) = 0;
    virtual bool running() const { return true; }
    // Whether the client's display paces the frames; then wait_frame waits for the next one
    // and gives its predicted display time (after the previous frame's), or nullopt when no
    // frame will come (the display's session ended): the run ends as when the client stops.
    virtual bool paced() const { return false; }
    virtual std::optional<Time> wait_frame() { return std::nullopt; }
};

// Why run() returned.
enum class LoopEnd {
    frame_count,  // the configured number of frames ran
    client,  // the client stopped running (a closed window, a write error)
    stopped,  // the stop predicate asked for it (SIGINT, SIGTERM)
};

class FrameLoop {
public:
    // The loop's slots and steps count from `origin` (the clock's now when not given).
    FrameLoop(Clock& clock, const FrameLoopConfig& config);
    FrameLoop(Clock& clock, const FrameLoopConfig& config, Time origin);

    // Runs frames until frame_count is reached, the client stops running or `stop` (asked
    // before each frame) returns true.
    LoopEnd run(FrameClient& client, const std::function<bool()>& stop = {});
    // Runs one frame and returns its timing; nullopt when a paced client had no frame.
    std::optional<FrameTiming> step(FrameClient& client);

    const FrameLoopConfig& config() const { return config_; }
    Time origin() const { return origin_; }
    std::int64_t frames() const { return frames_; }
    std::int64_t fixed_steps() const { return steps_; }
    std::int64_t dropped_steps() const { return dropped_steps_; }
    std::int64_t late_frames() const { return late_frames_; }
    std::int64_t dropped_slots() const { return dropped_slots_; }
    Time slot_time(std::int64_t k) const;
    // The display time of the last frame run (the run's end on the timeline); origin before any.
    Time last_display_time() const { return last_display_time_; }

private:
    // The fixed steps due by `now`, at most max_steps_per_frame of them (the rest dropped).
    void run_fixed_steps(FrameClient& client, Time now, FrameTiming& timing);
    // The frame's updates and draw, once its timing is known; then the frame is counted.
    void run_frame(FrameClient& client, FrameTiming& timing, Time steps_until);

    Clock& clock_;
    FrameLoopConfig config_;
    Time origin_;
    Time last_display_time_;
    std::int64_t frames_ = 0;
    std::int64_t next_slot_ = 1;
    std::int64_t steps_ = 0;  // fixed steps run
    std::int64_t step_index_ = 0;  // last grid step accounted for (run or dropped)
    std::int64_t dropped_steps_ = 0;
    std::int64_t late_frames_ = 0;
    std::int64_t dropped_slots_ = 0;
};

}  // namespace vergence::runtime
