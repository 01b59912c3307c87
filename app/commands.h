// The commands of `vergence`, one file each (app/<command>_command.cpp). Each adds its
// subcommand and its options to the top-level command line and returns what runs it once the
// line is parsed; main() only builds the top level, asks each to add itself and dispatches.
#pragma once

#include <functional>

namespace CLI {
class App;
}  // namespace CLI

namespace vergence::app {

struct Command {
    CLI::App* app = nullptr;  // the subcommand: true when it was given
    std::function<int()> run;  // checks what the parse left (numbers, files) and runs; the exit status
};

Command add_demo_command(CLI::App& cli);  // demo_command.cpp
Command add_rig_command(CLI::App& cli);  // rig_command.cpp
Command add_record_command(CLI::App& cli);  // record_command.cpp
Command add_replay_command(CLI::App& cli);  // replay_command.cpp
Command add_devices_command(CLI::App& cli);  // devices_command.cpp
Command add_hid_decode_command(CLI::App& cli);  // hid_decode_command.cpp
Command add_can_decode_command(CLI::App& cli);  // can_decode_command.cpp
Command add_skin_command(CLI::App& cli);  // skin_command.cpp
Command add_pick_command(CLI::App& cli);  // pick_command.cpp
Command add_xr_info_command(CLI::App& cli);  // xr_info_command.cpp

}  // namespace vergence::app
