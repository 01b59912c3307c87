#include "devices/gamepad.h"

#include <algorithm>
#include <iterator>
#include <string>

namespace vergence::devices {

namespace {

constexpr std::array<std::string_view, kGamepadButtons> kButtonNames = {"a",
                                                                        "b",
                                                                        "x",
                                                                        "y",
                                                                        "back",
                                                                        "guide",
                                                                        "start",
                                                                        "leftstick",
                                                                        "rightstick",
                                                                        "leftshoulder",
                                                                        "rightshoulder",
                                                                        "dpup",
                                                                        "dpdown",
                                                                        "dpleft",
                                                                        "dpright"};
constexpr std::array<std::string_view, kGamepadAxes> kAxisNames = {"leftx",  "lefty",       "rightx",
                                                                   "righty", "lefttrigger", "righttrigger"};

template <typename E, std::size_t N>
std::optional<E> find_name(const std::array<std::string_view, N>& names, std::string_view name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) return std::nullopt;
    return static_cast<E>(it - names.begin());
}

}  // namespace

std::string_view gamepad_name(GamepadButton b) { return kButtonNames[static_cast<std::size_t>(b)]; }
std::string_view gamepad_name(GamepadAxis a) { return kAxisNames[static_cast<std::size_t>(a)]; }
std::optional<GamepadButton> gamepad_button(std::string_view name) {
    return find_name<GamepadButton>(kButtonNames, name);
}
std::optional<GamepadAxis> gamepad_axis(std::string_view name) { return find_name<GamepadAxis>(kAxisNames, name); }

std::vector<ChannelInfo> gamepad_channels(std::string_view left_trigger, std::string_view right_trigger) {
    std::vector<ChannelInfo> c = {{ChannelKind::raw, "report", "", 0, 0}};
    for (const char* n : {"left x", "left y", "right x", "right y"}) c.push_back({ChannelKind::axis, n, "", -1, 1});
    c.push_back({ChannelKind::axis, std::string(left_trigger), "", 0, 1});
    c.push_back({ChannelKind::axis, std::string(right_trigger), "", 0, 1});
    c.push_back({ChannelKind::axis, "hat x", "", -1, 1});
    c.push_back({ChannelKind::axis, "hat y", "", -1, 1});
    return c;
}

namespace {

constexpr GamepadBinding kNumbered[] = {
    {"a", "button 1"},
    {"x", "button 2"},
    {"y", "button 3"},
    {"b", "button 4"},
    {"leftshoulder", "button 5"},
    {"rightshoulder", "button 6"},
    {"lefttrigger", "button 7"},
    {"righttrigger", "button 8"},
    {"back", "button 9"},
    {"start", "button 10"},
    {"leftstick", "button 11"},
    {"rightstick", "button 12"},
    {"dpup", "hat y", -1},
    {"dpdown", "hat y", 1},
    {"dpleft", "hat x", -1},
    {"dpright", "hat x", 1},
    {"leftx", "x"},
    {"lefty", "y"},
    {"rightx", "rz"},
    {"righty", "z"},
};

}  // namespace

std::span<const GamepadBinding> numbered_gamepad_table() { return kNumbered; }
std::span<const GamepadBinding> described_gamepad_table() {
    // Each control under its own name first (the first binding whose channel exists wins).
    static const std::vector<GamepadBinding> table = [] {
        std::vector<GamepadBinding> t;
        for (std::string_view n : kButtonNames) t.push_back({n, n});
        for (std::string_view n : kAxisNames) t.push_back({n, n});
        t.insert(t.end(), std::begin(kNumbered), std::end(kNumbered));
        return t;
    }();
    return table;
}

GamepadLayout::GamepadLayout(std::span<const GamepadBinding> table, const std::vector<ChannelInfo>& channels) {
    for (const GamepadBinding& g : table) {
        const auto button = gamepad_button(g.control);
        const auto axis = button ? std::nullopt : gamepad_axis(g.control);
        if (!button && !axis) continue;
        // A button is read from a button channel, or from half of an axis (a hat's); an axis
        // from an axis channel or a button one (a generic pad's trigger buttons). So a
        // described device's stick named "x" is never the x button.
        const auto fits = [&](ChannelKind k) {
            if (button) return g.sign == 0 ? k == ChannelKind::button : k == ChannelKind::axis;
            return k == ChannelKind::axis || k == ChannelKind::button;
        };
        int index = -1;
        for (std::size_t i = 0; i < channels.size(); ++i)
            if (channels[i].name == g.channel && fits(channels[i].kind)) {
                index = static_cast<int>(i);
                break;
            }
        if (index < 0) continue;
        Source& slot = button ? buttons_[static_cast<std::size_t>(*button)] : axes_[static_cast<std::size_t>(*axis)];
        if (slot.channel < 0) slot = {index, g.sign};
    }
}

bool GamepadLayout::empty() const {
    const auto unset = [](const Source& s) { return s.channel < 0; };
    return std::all_of(buttons_.begin(), buttons_.end(), unset) && std::all_of(axes_.begin(), axes_.end(), unset);
}

bool GamepadLayout::pressed(const Source& s, double v) {
    if (s.channel < 0) return false;
    if (s.sign == 0) return v != 0;
    return v * s.sign > 0.5;
}

double GamepadLayout::value(const Source& s, double v) {
    if (s.channel < 0) return 0;
    if (s.sign == 0) return v;
    return std::max(0.0, v * s.sign);
}

}  // namespace vergence::devices
