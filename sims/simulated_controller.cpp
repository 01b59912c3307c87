#include "sims/simulated_controller.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "devices/hid/usages.h"

namespace vergence::sims {

using devices::hid::usage;

const std::vector<std::uint8_t>& controller_descriptor() {
    static const std::vector<std::uint8_t> d = {
        0x05, 0x01,              // Usage Page (Generic Desktop)
        0x09, 0x05,              // Usage (Gamepad)
        0xa1, 0x01,              // Collection (Application)
        0x16, 0x01, 0x80,        //   Logical Minimum (-32767)
        0x26, 0xff, 0x7f,        //   Logical Maximum (32767)
        0x75, 0x10,              //   Report Size (16)
        0x95, 0x04,              //   Report Count (4)
        0x09, 0x30, 0x09, 0x31,  //   Usage (X), Usage (Y)
        0x09, 0x32, 0x09, 0x35,  //   Usage (Z), Usage (Rz)
        0x81, 0x02,              //   Input (Data, Variable, Absolute)
        0x15, 0x00,              //   Logical Minimum (0)
        0x25, 0x07,              //   Logical Maximum (7)
        0x35, 0x00,              //   Physical Minimum (0)
        0x46, 0x3b, 0x01,        //   Physical Maximum (315)
        0x65, 0x14,              //   Unit (English Rotation: degrees)
        0x75, 0x04,              //   Report Size (4)
        0x95, 0x01,              //   Report Count (1)
        0x09, 0x39,              //   Usage (Hat switch)
        0x81, 0x42,              //   Input (Data, Variable, Absolute, Null State)
        0x65, 0x00,              //   Unit (None)
        0x81, 0x03,              //   Input (Constant, Variable): 4 bits of padding
        0x05, 0x09,              //   Usage Page (Button)
        0x19, 0x01,              //   Usage Minimum (1)
        0x29, 0x10,              //   Usage Maximum (16)
        0x15, 0x00,              //   Logical Minimum (0)
        0x25, 0x01,              //   Logical Maximum (1)
        0x75, 0x01,              //   Report Size (1)
        0x95, 0x10,              //   Report Count (16)
        0x81, 0x02,              //   Input (Data, Variable, Absolute)
        0xc0,                    // End Collection
    };
    return d;
}

namespace {

bool number(std::string_view s, double& out) {
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

Result<std::vector<HidStep>> parse_controller_script(const std::string& text, const std::string& origin) {
    std::vector<HidStep> steps;
    std::istringstream in(text);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
        ++n;
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        std::istringstream words(line);
        std::string t, cmd, a, b, extra;
        if (!(words >> t)) continue;  // blank
        const std::string where = origin + ":" + std::to_string(n) + ": ";
        double seconds = 0;
        if (!number(t, seconds) || seconds < 0 || seconds > 9e9)
            return Error{where + "expected a time in seconds (0 to 9e9), got '" + t + "'"};
        if (!(words >> cmd >> a)) return Error{where + "expected '<seconds> <axis|press|release|hat> ...'"};
        words >> b;
        if (words >> extra) return Error{where + "unexpected '" + extra + "' at the end"};
        HidStep s;
        s.t = from_seconds(seconds);
        if (!steps.empty() && s.t < steps.back().t) return Error{where + "time goes backwards"};
        if (cmd == "axis") {
            static const std::pair<const char*, std::uint32_t> kAxes[] = {
                {"x", devices::hid::kX}, {"y", devices::hid::kY}, {"z", devices::hid::kZ}, {"rz", devices::hid::kRz}};
            s.usage = 0;
            for (const auto& [name, u] : kAxes)
                if (a == name) s.usage = u;
            if (!s.usage) return Error{where + "unknown axis '" + a + "'; the controller has x, y, z, rz"};
            double v = 0;
            if (!number(b, v) || v < -1 || v > 1) return Error{where + "axis value must be a number in -1..1"};
            s.value = std::lround(v * 32767);
        } else if (cmd == "press" || cmd == "release") {
            double button = 0;
            if (!number(a, button) || button < 1 || button > 16 || button != std::floor(button) || !b.empty())
                return Error{where + "expected a button number 1..16"};
            s.usage = usage(devices::hid::kPageButton, static_cast<std::uint16_t>(button));
            s.value = cmd == "press" ? 1 : 0;
        } else if (cmd == "hat") {
            static const char* kDirs[] = {"n", "ne", "e", "se", "s", "sw", "w", "nw"};
            s.usage = devices::hid::kHat;
            s.value = -1;
            for (int k = 0; k < 8; ++k)
                if (a == kDirs[k]) s.value = k;
            if (a == "centre" || a == "center") s.value = 8;  // the null value: centred
            if (s.value < 0 || !b.empty()) return Error{where + "hat direction must be n, ne, e, se, s, sw, w, nw or centre"};
        } else {
            return Error{where + "unknown command '" + cmd + "'; use axis, press, release or hat"};
        }
        steps.push_back(s);
    }
    return steps;
}

Result<std::vector<HidStep>> load_controller_script(const std::string& path) {
    std::ifstream in(path);
    if (!in) return Error{"cannot read controller script " + path};
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_controller_script(ss.str(), path);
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
