// The description of a CAN device (docs/DEVICES.md): a JSON file that names the interface,
// the DBC file and how signals map onto channels (axes with a range, buttons with a threshold
// or a value, poses) and which signals the runtime sends (outputs, at their message's cycle
// time). Reading one checks it whole against its DBC: errors name the file and the entry
// ("wheel.json: axes[1].signal: ..."). The driver that runs it is can_device.h.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.h"
#include "devices/can/dbc.h"
#include "devices/can/dbc_codec.h"
#include "devices/device.h"

namespace vergence::devices::can {

struct SignalRef {
    std::string message, signal;  // names in the DBC
};

struct AxisMapping {
    std::string channel;
    SignalRef source;
    double from_min = -1, from_max = 1;  // "range": the signal's physical values...
    double to_min = -1, to_max = 1;  // "to": ...mapped linearly onto these (clamped)
};

struct ButtonMapping {
    std::string channel;
    SignalRef source;
    std::optional<double> threshold;  // pressed when the physical value >= threshold
    std::optional<RawInt> value;  // pressed when the raw value equals this (a label resolved)
    std::optional<double> float_value;  // a float signal's: pressed when it decodes to this physical value
};

// A pose from signals: position in metres (the DBC unit "mm" or "cm" scaled), orientation as
// yaw (about +y), pitch (about +x) and roll (about -z, the forward axis) in degrees (or
// radians when the unit says "rad"), applied yaw * pitch * roll. Unnamed components are 0.
struct PoseMapping {
    std::string channel;
    std::string message;
    std::array<std::string, 3> position;  // x, y, z signal names (may be empty)
    std::array<std::string, 3> orientation;  // yaw, pitch, roll signal names (may be empty)
};

struct OutputMapping {
    std::string name;  // the output's name (Device::outputs)
    SignalRef target;
    std::string from;  // what the application feeds it, free text for the application ("head.position.y")
};

struct CanDeviceConfig {
    std::string path;  // the description file
    std::string name, role, interface, dbc_path;
    Database dbc;
    std::vector<AxisMapping> axes;
    std::vector<ButtonMapping> buttons;
    std::vector<PoseMapping> poses;
    std::vector<OutputMapping> outputs;
    std::optional<double> stale_after_ms;  // instead of three cycle times

    DeviceDescriptor descriptor() const;  // what a source presents for it
    // The messages the mappings read (for the kernel's filters).
    std::vector<const Message*> input_messages() const;
};

// Reads the description and its DBC (a relative path is relative to the description).
Result<CanDeviceConfig> load_can_device(const std::string& path);
Result<CanDeviceConfig> parse_can_device(std::string_view json_text, const std::string& path);

// A signal's GenSigStartValue (raw) as the bits an output message starts with: 0 without
// one; an error when it is not a raw value the signal's bits hold.
Result<std::uint64_t> start_bits(const Signal& s);

}  // namespace vergence::devices::can
