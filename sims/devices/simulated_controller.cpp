#include "sims/devices/simulated_controller.h"

#include <cmath>
#include <cstdio>
#include <optional>

#include "base/input_file.h"
#include "base/text_lines.h"
#include "devices/hid/usages.h"

namespace vergence::sims {

using devices::hid::usage;

const std::vector<std::uint8_t>& controller_descriptor() {
    static const std::vector<std::uint8_t> d = {
        0x05, 0x01,  // Usage Page (Generic Desktop)
        0x09, 0x05,  // Usage (Gamepad)
        0xa1, 0x01,  // Collection (Application)
        0x16, 0x01, 0x80,  //   Logical Minimum (-32767)
        0x26, 0xff, 0x7f,  //   Logical Maximum (32767)
        0x75, 0x10,  //   Report Size (16)
        0x95, 0x04,  //   Report Count (4)
        0x09, 0x30, 0x09, 0x31,  //   Usage (X), Usage (Y)
        0x09, 0x32, 0x09, 0x35,  //   Usage (Z), Usage (Rz)
        0x81, 0x02,  //   Input (Data, Variable, Absolute)
        0x15, 0x00,  //   Logical Minimum (0)
        0x25, 0x07,  //   Logical Maximum (7)
        0x35, 0x00,  //   Physical Minimum (0)
        0x46, 0x3b, 0x01,  //   Physical Maximum (315)
        0x65, 0x14,  //   Unit (English Rotation: degrees)
        0x75, 0x04,  //   Report Size (4)
        0x95, 0x01,  //   Report Count (1)
        0x09, 0x39,  //   Usage (Hat switch)
        0x81, 0x42,  //   Input (Data, Variable, Absolute, Null State)
        0x65, 0x00,  //   Unit (None)
        0x81, 0x03,  //   Input (Constant, Variable): 4 bits of padding
        0x05, 0x09,  //   Usage Page (Button)
        0x19, 0x01,  //   Usage Minimum (1)
        0x29, 0x10,  //   Usage Maximum (16)
        0x15, 0x00,  //   Logical Minimum (0)
        0x25, 0x01,  //   Logical Maximum (1)
        0x75, 0x01,  //   Report Size (1)
        0x95, 0x10,  //   Report Count (16)
        0x81, 0x02,  //   Input (Data, Variable, Absolute)
        0xc0,  // End Collection
    };
    return d;
}

namespace {

// What separates a script's words: white space as the C locale's isspace has it (the script
// reader split lines with std::istream's >> before it used base/text_lines.h).
constexpr std::string_view kScriptSpace = " \t\r\v\f";

// One script line, split into words: the time, the command and what each command takes.
struct ScriptLine {
    std::vector<std::string> words;
    std::string where;  // "file:line: "
    // An error if the line has not exactly `n` words after the command; `what` names them.
    std::optional<Error> arity(std::size_t n, const std::string& what) const {
        const std::string& cmd = words[1];
        if (words.size() < 2 + n) return Error{where + "'" + cmd + "' needs " + what + ", and the line ends before it"};
        if (words.size() > 2 + n)
            return Error{where + "unexpected '" + words[2 + n] + "' after " + what + " ('" + cmd + "' takes " +
                         (n == 1 ? "one word" : std::to_string(n) + " words") + ")"};
        return std::nullopt;
    }
};

}  // namespace

Result<std::vector<HidStep>> parse_controller_script(const std::string& text, const std::string& origin) {
    std::vector<HidStep> steps;
    for (const Line& line : split_lines(text)) {
        std::string_view text_line = line.text;
        if (const auto hash = text_line.find('#'); hash != std::string_view::npos)
            text_line = text_line.substr(0, hash);
        ScriptLine l;
        l.where = where(origin, line.number);
        for (const std::string_view w : split_words(text_line, kScriptSpace)) l.words.emplace_back(w);
        if (l.words.empty()) continue;  // blank
        const std::string& t = l.words[0];
        double seconds = 0;
        if (!parse_number(t, seconds) || seconds < 0 || seconds > 9e9)
            return Error{l.where + "expected a time in seconds (0 to 9e9), got '" + t + "'"};
        if (l.words.size() < 2)
            return Error{l.where + "expected a command after the time: axis, press, release or hat"};
        const std::string& cmd = l.words[1];
        HidStep s;
        s.t = from_seconds(seconds);
        if (!steps.empty() && s.t < steps.back().t) {
            char before[32];
            std::snprintf(before, sizeof before, "%g", to_seconds(steps.back().t));
            return Error{l.where + "time goes backwards: " + t + " s comes after a step at " + before + " s"};
        }
        if (cmd == "axis") {
            if (auto e = l.arity(2, "an axis (x, y, z, rz) and a value in -1..1")) return *e;
            const std::string& a = l.words[2];
            const std::string& b = l.words[3];
            static const std::pair<const char*, std::uint32_t> kAxes[] = {
                {"x", devices::hid::kX}, {"y", devices::hid::kY}, {"z", devices::hid::kZ}, {"rz", devices::hid::kRz}};
            s.usage = 0;
            for (const auto& [name, u] : kAxes)
                if (a == name) s.usage = u;
            if (!s.usage) return Error{l.where + "unknown axis '" + a + "'; the controller has x, y, z, rz"};
            double v = 0;
            if (!parse_number(b, v) || v < -1 || v > 1)
                return Error{l.where + "axis value must be a number in -1..1, got '" + b + "'"};
            s.value = std::lround(v * 32767);
        } else if (cmd == "press" || cmd == "release") {
            if (auto e = l.arity(1, "a button number 1..16")) return *e;
            const std::string& a = l.words[2];
            double button = 0;
            if (!parse_number(a, button) || button < 1 || button > 16 || button != std::floor(button))
                return Error{l.where + "expected a button number 1..16, got '" + a + "'"};
            s.usage = usage(devices::hid::kPageButton, static_cast<std::uint16_t>(button));
            s.value = cmd == "press" ? 1 : 0;
        } else if (cmd == "hat") {
            if (auto e = l.arity(1, "a direction (n, ne, e, se, s, sw, w, nw or centre)")) return *e;
            const std::string& a = l.words[2];
            static const char* kDirs[] = {"n", "ne", "e", "se", "s", "sw", "w", "nw"};
            s.usage = devices::hid::kHat;
            s.value = -1;
            for (int k = 0; k < 8; ++k)
                if (a == kDirs[k]) s.value = k;
            if (a == "centre" || a == "center") s.value = 8;  // the null value: centred
            if (s.value < 0)
                return Error{l.where + "hat direction must be n, ne, e, se, s, sw, w, nw or centre, got '" + a + "'"};
        } else {
            return Error{l.where + "unknown command '" + cmd + "'; use axis, press, release or hat"};
        }
        steps.push_back(s);
    }
    return steps;
}

Result<std::vector<HidStep>> load_controller_script(const std::string& path) {
    auto text = read_input_file(path);
    if (!text) return Error{"controller script: " + text.error().message};
    return parse_controller_script(*text, path);
}

SimulatedHidConfig controller_config(std::vector<HidStep> script, const std::string& path) {
    SimulatedHidConfig c;
    c.info.path = path;
    c.info.name = "Vergence Simulated Gamepad";
    c.info.bus = 3;
    c.info.vendor = 0x1209;
    c.info.product = 0x0001;
    c.info.serial = "sim-0001";
    c.descriptor = controller_descriptor();
    c.script = std::move(script);
    return c;
}

}  // namespace vergence::sims
