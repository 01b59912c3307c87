// The standard gamepad vocabulary: the controls of SDL's game controller naming (a, b, x, y,
// back, guide, start, leftstick, rightstick, leftshoulder, rightshoulder, dpup, dpdown,
// dpleft, dpright; the axes leftx, lefty, rightx, righty, lefttrigger, righttrigger), so that
// an application binds to `a` whatever pad is plugged in. A gamepad driver keeps its own
// channel names (a DualShock's "cross", an Xbox pad's "a", a generic pad's "button 1": what
// recordings and `devices --json` show) and publishes a table that says which channel each
// control is read from; the hub hands it to the device's proxy (DeviceProxy::pressed and
// DeviceProxy::value).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "devices/sample.h"

namespace vergence::devices {

enum class GamepadButton : std::uint8_t {
    a,
    b,
    x,
    y,
    back,
    guide,
    start,
    leftstick,
    rightstick,
    leftshoulder,
    rightshoulder,
    dpup,
    dpdown,
    dpleft,
    dpright,
};
enum class GamepadAxis : std::uint8_t { leftx, lefty, rightx, righty, lefttrigger, righttrigger };
inline constexpr std::size_t kGamepadButtons = 15, kGamepadAxes = 6;

std::string_view gamepad_name(GamepadButton b);
std::string_view gamepad_name(GamepadAxis a);
std::optional<GamepadButton> gamepad_button(std::string_view name);
std::optional<GamepadAxis> gamepad_axis(std::string_view name);

// The channels a gamepad's device starts with, in the order its drivers emit them: the raw
// "report", the sticks "left x", "left y", "right x", "right y" (-1..1, y down), the triggers
// under the driver's names (0..1: a DualShock's "l2" and "r2", an Xbox pad's "lt" and "rt"),
// and the hat "hat x", "hat y" (-1, 0, 1; north is y = -1). The driver's buttons follow.
std::vector<ChannelInfo> gamepad_channels(std::string_view left_trigger, std::string_view right_trigger);

// One line of a driver's table: the control (an SDL name) and the channel it is read from.
// `sign` picks half of an axis channel: a hat's "hat x" gives dpleft (-1) and dpright (+1).
struct GamepadBinding {
    std::string_view control;
    std::string_view channel;
    int sign = 0;
};

// The table of a pad whose channels are numbered as the HID Button page and named as the
// Generic Desktop axes (the generic HID driver's channels; the layout of Vergence's simulated
// gamepad): buttons 1 to 4 are a, x, y, b, 5 and 6 the shoulders, 7 and 8 the triggers (as
// 0 or 1), 9 and 10 back and start, 11 and 12 the sticks' clicks; x and y the left stick, rz
// and z the right one; the hat the dpad.
std::span<const GamepadBinding> numbered_gamepad_table();
// The table of a device whose channels its user named (a CAN device's description): a
// channel named after a control ("a", "leftx", "dpup") is that control, and otherwise the
// numbered names above apply ("button 1" is a).
std::span<const GamepadBinding> described_gamepad_table();

// A driver's table resolved against its channels: for each control, the channel it reads.
class GamepadLayout {
public:
    struct Source {
        int channel = -1;  // index into the device's channels; -1: the pad has no such control
        int sign = 0;  // 0: the whole channel; -1 or +1: that half of an axis
        bool operator==(const Source&) const = default;
    };

    GamepadLayout() = default;
    // Channels the table names that the device lacks are left out (a pad without a hat has no
    // dpad); a control named twice keeps its first channel that exists (a DualShock's "share"
    // and a DualSense's "create" are both back).
    GamepadLayout(std::span<const GamepadBinding> table, const std::vector<ChannelInfo>& channels);
    // A layout already resolved (by another process's driver: devices/mirror/hub_mirror.h),
    // one Source per control in the order of GamepadButton and GamepadAxis.
    GamepadLayout(const std::array<Source, kGamepadButtons>& buttons, const std::array<Source, kGamepadAxes>& axes)
        : buttons_(buttons), axes_(axes) {}
    bool operator==(const GamepadLayout&) const = default;

    const Source& button(GamepadButton b) const { return buttons_[static_cast<std::size_t>(b)]; }
    const Source& axis(GamepadAxis a) const { return axes_[static_cast<std::size_t>(a)]; }
    bool empty() const;
    // How a control reads from its channel's last value: a button is pressed when its button
    // channel is non-zero, or its half of an axis is past half way; an axis takes the value
    // (a button channel behind an axis, such as a generic pad's trigger button, gives 0 or 1).
    static bool pressed(const Source& s, double channel_value);
    static double value(const Source& s, double channel_value);

private:
    std::array<Source, kGamepadButtons> buttons_{};
    std::array<Source, kGamepadAxes> axes_{};
};

}  // namespace vergence::devices
