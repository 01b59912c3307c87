// What a run gives its application (AppContext): the scene and the viewer, the devices by
// role, the controller's bindings, the stereo rig and output mode, and the pointers' pick
// world. The run's client (app_client.h) drives it: the bindings when a slot opens, the
// pointers each fixed step.
#pragma once

#include <functional>
#include <memory>
#include <variant>
#include <vector>

#include "application/application.h"
#include "application/pointers.h"
#include "application/run_devices.h"
#include "stereo/rig.h"

namespace vergence::application {

class RunContext final : public AppContext {
public:
    RunContext(RunDevices& devices, stereo::StereoRig rig, stereo::OutputMode mode, bool collide);

    runtime::Scene& scene() override { return *scene_; }
    void set_scene(std::unique_ptr<runtime::Scene> scene) override;
    runtime::ViewPlatform& platform() override { return platform_; }
    const devices::DeviceProxy& head() const override { return *devices_.head; }
    const devices::DeviceProxy& hand() const override { return *devices_.hand; }
    const devices::DeviceProxy& controller() const override { return *devices_.controller; }
    void on_press(devices::GamepadButton button, std::function<void()> action) override;
    void hold(devices::GamepadButton button, interaction::Manipulation manipulation) override;
    void hold(devices::GamepadAxis trigger, interaction::Manipulation manipulation) override;
    stereo::OutputMode output_mode() const override { return mode_; }
    void set_output_mode(stereo::OutputMode mode) override;
    double ipd_m() const override { return rig_.ipd(); }
    void set_ipd(double ipd_m) override;
    interaction::PickWorld& pick_world() override { return pointers_.world(); }
    bool viewer_collides() const override { return collide_; }
    void pulse(std::string_view role, double seconds, double amplitude) override {
        if (haptics_) haptics_(role, seconds, amplitude);
    }
    void quit() override { quit_ = true; }

    // Where pulse() goes (a headset's controllers); none: pulses are dropped.
    using Haptics = std::function<void(std::string_view role, double seconds, double amplitude)>;
    void set_haptics(Haptics h) { haptics_ = std::move(h); }

    // A headset's run: its frames are both eyes side by side, set_output_mode is ignored.
    void fix_output_mode() { mode_fixed_ = true; }
    // The scene is prepared for drawing: set_scene is refused from now on.
    void seal() { sealed_ = true; }
    // The slot has opened and the devices are drained: each press binding whose button went
    // down since the last call acts, and the pointers learn what the hand holds.
    void apply_bindings();
    stereo::StereoRig& rig() { return rig_; }
    Pointers& pointers() { return pointers_; }
    bool quit_requested() const { return quit_; }

private:
    struct Press {
        devices::GamepadButton button;
        std::function<void()> action;
        bool down = false;  // as of the last apply_bindings
    };
    struct Hold {
        std::variant<devices::GamepadButton, devices::GamepadAxis> control;
        interaction::Manipulation manipulation;
    };
    HeldManipulation held() const;

    RunDevices& devices_;
    std::unique_ptr<runtime::Scene> scene_;
    runtime::ViewPlatform platform_;
    stereo::StereoRig rig_;
    stereo::OutputMode mode_;
    const stereo::OutputMode start_mode_;  // quad_buffer only where the run started in it
    bool collide_;
    bool quit_ = false;
    bool sealed_ = false;
    bool mode_fixed_ = false;
    std::vector<Press> presses_;
    std::vector<Hold> holds_;
    Pointers pointers_;
    Haptics haptics_;
};

}  // namespace vergence::application
