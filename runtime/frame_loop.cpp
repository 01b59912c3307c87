#include "runtime/frame_loop.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

namespace vergence::runtime {

FrameLoop::FrameLoop(Clock& clock, const FrameLoopConfig& config) : FrameLoop(clock, config, clock.now()) {}

FrameLoop::FrameLoop(Clock& clock, const FrameLoopConfig& config, Time origin)
    : clock_(clock), config_(config), origin_(origin), last_display_time_(origin) {
    // Grid ticks are whole nanoseconds from the origin (grid_time): a rate must be finite and
    // give a period between 1 ns and 1000 s, or the ticks overflow and step() never finds a
    // slot ahead (a rate of 1e-10 Hz spun there).
    for (const double rate : {config_.update_rate_hz, config_.display_rate_hz})
        if (!(rate >= 1e-3 && rate <= 1e9)) throw std::invalid_argument("FrameLoop: rates must be in [1e-3, 1e9] Hz");
    if (config_.max_steps_per_frame < 1) throw std::invalid_argument("FrameLoop: max steps < 1");
}

Time FrameLoop::slot_time(std::int64_t k) const { return grid_time(origin_, k, config_.display_rate_hz); }

std::optional<FrameTiming> FrameLoop::step(FrameClient& client) {
    FrameTiming timing;
    timing.index = frames_;
    if (client.paced()) {
        const std::optional<Time> t = client.wait_frame();
        if (!t) return std::nullopt;
        // The display's own times, which a runtime keeps increasing; one that did not would
        // run the updates backwards, so it is moved just past the previous.
        timing.slot = next_slot_;
        timing.slot_open = last_display_time_;
        timing.display_time = std::max(*t, last_display_time_ + 1);
        client.begin_frame(timing);
        run_frame(client, timing, timing.slot_open);
        return timing;
    }

    // The frame targets the first slot still ahead of us; slots already past are dropped. The
    // slot comes from the grid, not from counting up to it: after a long stall a count would
    // step through every slot missed.
    const Time now0 = clock_.now();
    const std::int64_t k = std::max(next_slot_, grid_ticks_until(origin_, now0, config_.display_rate_hz));
    timing.dropped_slots = k - next_slot_;
    dropped_slots_ += timing.dropped_slots;
    timing.slot = k;
    timing.slot_open = slot_time(k - 1);
    timing.display_time = slot_time(k);
    clock_.sleep_until(timing.slot_open);
    client.begin_frame(timing);
    run_frame(client, timing, clock_.now());
    return timing;
}

// Fixed updates for every step whose time has come.
void FrameLoop::run_fixed_steps(FrameClient& client, Time now, FrameTiming& timing) {
    const std::int64_t due = grid_ticks_until(origin_, now, config_.update_rate_hz) - 1;
    const double dt = 1.0 / config_.update_rate_hz;
    if (due - step_index_ > config_.max_steps_per_frame) {
        const std::int64_t skip = due - step_index_ - config_.max_steps_per_frame;
        dropped_steps_ += skip;
        step_index_ += skip;
    }
    while (step_index_ < due) {
        ++step_index_;
        client.fixed_update(step_index_, grid_time(origin_, step_index_, config_.update_rate_hz), dt);
        ++steps_;
        ++timing.fixed_steps;
    }
}

void FrameLoop::run_frame(FrameClient& client, FrameTiming& timing, Time steps_until) {
    run_fixed_steps(client, steps_until, timing);
    client.frame(timing);
    if (clock_.now() > timing.display_time) ++late_frames_;
    next_slot_ = timing.slot + 1;
    last_display_time_ = timing.display_time;
    ++frames_;
}

LoopEnd FrameLoop::run(FrameClient& client, const std::function<bool()>& stop) {
    for (;;) {
        if (config_.frame_count != 0 && frames_ >= config_.frame_count) return LoopEnd::frame_count;
        if (!client.running()) return LoopEnd::client;
        if (stop && stop()) return LoopEnd::stopped;
        if (!step(client)) return LoopEnd::client;
    }
}

}  // namespace vergence::runtime
