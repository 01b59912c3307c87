// The devices a run uses, behind one DeviceHub: the head tracker (simulated, or a
// recorded session's head stream), an optional simulated controller and hand, or every device of a
// recorded session when replaying; and, when recording, the recorder that taps them all.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <glm/vec3.hpp>

#include "application/output_dir.h"
#include "application/run_options.h"
#include "application/xr_run.h"
#include "base/clock.h"
#include "devices/can/can_device.h"
#include "devices/hub.h"
#include "devices/mirror/hub_mirror.h"
#include "devices/record/recorder.h"
#include "devices/replay/replay_source.h"
#include "sims/devices/simulated_source.h"

namespace vergence::application {

struct RunDevices {
    std::unique_ptr<devices::DeviceHub> hub;
    sims::SimulatedSource* sims = nullptr;  // owned by the hub
    devices::DeviceSource* net = nullptr;  // the network trackers' (net_devices.h), owned by the hub
    devices::replay::ReplaySource* replay = nullptr;  // owned by the hub
    std::unique_ptr<devices::record::SessionRecorder> recorder;  // made when a recording starts
    devices::DeviceProxy* head = nullptr;  // role "head"
    devices::DeviceProxy* controller = nullptr;  // role "controller"
    devices::DeviceProxy* hand = nullptr;  // role "hand": a tracked controller's pose
    // --can: what the description says the runtime feeds its outputs with ("from").
    std::vector<devices::can::OutputMapping> can_outputs;
    std::string can_role;
    std::unique_ptr<XrInputs> xr_inputs;  // --xr: the headset's head, hands and controllers
    devices::mirror::MirrorSource* mirror = nullptr;  // a cluster worker's: the master's devices, owned by the hub
};

inline constexpr double kTrackerRateHz = 1000.0;

// Where the head rests before a tracker speaks, and where the simulated trackers move: in front
// of the screen's centre, (0, 0, D), or at a display file's head; looking at the (first)
// screen's centre, the orbit's axis its normal.
struct ViewerRest {
    glm::dvec3 head{0.0, 0.0, 0.65};
    glm::dvec3 look_at{0.0};
    glm::dvec3 axis{0.0, 0.0, 1.0};
};

// The hub reads devices on the caller's thread with a virtual clock and on reader threads
// with a real one. `epoch` is the run's start on the timeline; `rest` places the simulated
// trackers.
// --controller hid, hid:/dev/hidrawN; --tracker the same: real HID devices through hidraw.
bool uses_real_devices(const RunOptions& o);

// `dir` must be a folder (a session's): `spec` is the flag and value as typed, for the error.
Status check_session_folder(const std::string& spec, const std::string& dir);

// A device named on the command line that cannot be opened (no such file, not a hidraw node,
// no permission: the udev rule to install) is an error; a device picked by kind (hid, usb)
// that is not plugged in is a notice on stderr that the run waits for it.
// The recorder is not among them: it is made when the recording starts (SessionFolder).
Result<RunDevices> make_run_devices(const RunOptions& o, Clock& clock, bool virtual_clock, Time epoch,
                                    const ViewerRest& rest);

// A cluster worker's devices: a pumped hub that mirrors the master's (devices/mirror), with
// the proxies make_run_devices makes.
Result<RunDevices> make_mirror_devices(Clock& clock);

// The files a recording keeps of a CAN description: its DBC, and the description as
// kSessionCanDevice with "dbc" naming the copy, so the session replays wherever it goes.
// Read and checked now; written when the recording starts.
Result<std::vector<SessionFolder::File>> session_can_files(const std::string& description);

}  // namespace vergence::application
