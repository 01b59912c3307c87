#include "application/run_context.h"

#include <algorithm>
#include <stdexcept>

namespace vergence::application {

RunContext::RunContext(RunDevices& devices, stereo::StereoRig rig, stereo::OutputMode mode, bool collide)
    : devices_(devices), scene_(std::make_unique<runtime::Scene>()), rig_(std::move(rig)), mode_(mode),
      start_mode_(mode), collide_(collide) {}

void RunContext::set_scene(std::unique_ptr<runtime::Scene> scene) {
    if (sealed_) throw std::logic_error("AppContext::set_scene after build(): the renderer has prepared the scene");
    if (!scene) throw std::invalid_argument("AppContext::set_scene: no scene");
    scene_ = std::move(scene);
}

void RunContext::on_press(devices::GamepadButton button, std::function<void()> action) {
    presses_.push_back({button, std::move(action)});
}

void RunContext::hold(devices::GamepadButton button, interaction::Manipulation manipulation) {
    holds_.push_back({button, manipulation});
}

void RunContext::hold(devices::GamepadAxis trigger, interaction::Manipulation manipulation) {
    holds_.push_back({trigger, manipulation});
}

void RunContext::set_output_mode(stereo::OutputMode mode) {
    // Quad-buffer stereo draws to a stereo visual's back buffers, which only a window opened
    // for it has.
    if (mode == stereo::OutputMode::quad_buffer && start_mode_ != mode) return;
    if (mode_fixed_) return;
    mode_ = mode;
}

void RunContext::set_ipd(double ipd_m) { rig_.set_ipd(std::clamp(ipd_m, 0.0, 0.2)); }

void RunContext::apply_bindings() {
    const devices::DeviceProxy& c = *devices_.controller;
    // Every button's state first, then the actions: an action that rebinds sees this frame's
    // presses as they were.
    std::vector<std::size_t> pressed;
    for (std::size_t i = 0; i < presses_.size(); ++i) {
        const bool down = c.pressed(presses_[i].button);
        if (down && !presses_[i].down) pressed.push_back(i);
        presses_[i].down = down;
    }
    for (std::size_t i : pressed) {
        const std::function<void()> action = presses_[i].action;  // an action may bind more
        action();
    }
    pointers_.hold(held());
}

// A trigger holds its manipulation past half way (a generic pad's trigger button is 0 or 1).
HeldManipulation RunContext::held() const {
    const devices::DeviceProxy& c = *devices_.controller;
    HeldManipulation h;
    for (const Hold& b : holds_) {
        std::optional<devices::Sample> last;
        bool held = false;
        if (const auto* button = std::get_if<devices::GamepadButton>(&b.control)) {
            last = c.last(*button);
            held = c.pressed(*button);
        } else {
            const auto axis = std::get<devices::GamepadAxis>(b.control);
            last = c.last(axis);
            held = c.value(axis) > 0.5;
        }
        if (!last) continue;
        h.since = std::max(h.since, last->arrival);
        if (held && h.held == interaction::Manipulation::none) h.held = b.manipulation;
    }
    return h;
}

}  // namespace vergence::application
