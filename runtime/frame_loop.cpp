#include "runtime/frame_loop.h"

#include <stdexcept>

namespace vergence::runtime {

FrameLoop::FrameLoop(Clock& clock, const FrameLoopConfig& config)
    : clock_(clock), config_(config), origin_(clock.now()) {
    if (!(config_.update_rate_hz > 0) || !(config_.display_rate_hz > 0))
        throw std::invalid_argument("FrameLoop: rates must be positive");
    if (config_.max_steps_per_frame < 1) throw std::invalid_argument("FrameLoop: max steps < 1");
}

Time FrameLoop::slot_time(std::int64_t k) const {
    return grid_time(origin_, k, config_.display_rate_hz);
}

FrameTiming FrameLoop::step(FrameClient& client) {
    FrameTiming timing;
    timing.index = frames_;

    // The frame targets the first slot still ahead of us; slots already past are dropped.
    std::int64_t k = next_slot_;
    const Time now0 = clock_.now();
    while (slot_time(k) <= now0) ++k;
    timing.dropped_slots = k - next_slot_;
    dropped_slots_ += timing.dropped_slots;
    timing.slot = k;
    timing.slot_open = slot_time(k - 1);
    timing.display_time = slot_time(k);
    clock_.sleep_until(timing.slot_open);
    client.begin_frame(timing);

    // Fixed updates for every step whose time has come.
    const Time now = clock_.now();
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

    client.frame(timing);
    if (clock_.now() > timing.display_time) ++late_frames_;
    next_slot_ = k + 1;
    ++frames_;
    return timing;
}

void FrameLoop::run(FrameClient& client) {
    while (client.running() && (config_.frame_count == 0 || frames_ < config_.frame_count))
        step(client);
}

}  // namespace vergence::runtime
