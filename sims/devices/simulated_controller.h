// A simulated gamepad: a built-in HID report descriptor (four 16-bit axes x, y, z, rz, a
// hat switch, sixteen buttons; USB 1209:0001, the pid.codes test product) driven by a small
// timeline script, so that everything downstream (the generic HID driver, recording,
// replay) sees what a real gamepad would send.
//
// Script format (docs/FORMATS.md), one step per line, `#` starts a comment:
//     <seconds> axis <x|y|z|rz> <value in -1..1>
//     <seconds> press <button 1..16>
//     <seconds> release <button 1..16>
//     <seconds> hat <n|ne|e|se|s|sw|w|nw|centre>
// Times count from the start of the run (0 to 9e9 s) and may not go backwards. Each command
// takes exactly its words; an error says what is missing, extra or out of range, at file:line.
#pragma once

#include <string>
#include <vector>

#include "base/result.h"
#include "sims/devices/simulated_hid.h"

namespace vergence::sims {

// The controller's report descriptor (an 11-byte input report without a report ID).
const std::vector<std::uint8_t>& controller_descriptor();

// Parses a script; an error names the file (or "script") and the line.
Result<std::vector<HidStep>> parse_controller_script(const std::string& text, const std::string& origin = "script");
// Reads and parses a script file; only a regular file is read (base/input_file.h).
Result<std::vector<HidStep>> load_controller_script(const std::string& path);

// The configuration of a simulated controller for a script.
SimulatedHidConfig controller_config(std::vector<HidStep> script, const std::string& path = "sim:controller");

}  // namespace vergence::sims
