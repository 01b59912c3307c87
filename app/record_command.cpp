// `vergence record --out DIR [--duration S] -- demo ...`: a demo run whose every device stream
// goes into a session folder (the run itself is the demo's, demo_run.cpp).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli_flags.h"
#include "app/commands.h"
#include "app/demo_options.h"

namespace vergence::app {

Command add_record_command(CLI::App& cli) {
    struct State {
        std::string out;
        std::optional<double> duration;
        std::vector<std::string> command;
        NumericFlags numbers;
        CLI::Option* duration_option = nullptr;
    };
    auto s = std::make_shared<State>();
    auto* rec =
        cli.add_subcommand("record", "Record every device's stream while a demo runs: record --out DIR -- demo ...");
    rec->add_option("--out", s->out, "Session folder to write")->required();
    s->duration_option = s->numbers.number(*rec, "--duration", s->duration, {0, 1e9, "s", true},
                                           "Seconds to record, rounded up to whole frames (sets the demo's --frames)");
    rec->add_option("command", s->command, "The demo command after --: demo <scene> [demo flags]")->required();
    return {rec, [s] {
                if (auto st = s->numbers.check(); !st) return fail(st.error().message);
                std::vector<std::string>& command = s->command;
                auto parsed = parse_demo_command(command, "record", command);
                if (!parsed) return fail(parsed.error().message);
                if (s->duration) {
                    auto frames = frames_for_duration("record --duration " + s->duration_option->as<std::string>(),
                                                      *s->duration, parsed->rate_hz);
                    if (!frames) return fail(frames.error().message);
                    parsed->frames = *frames;
                    command.push_back("--frames");
                    command.push_back(std::to_string(parsed->frames));
                }
                // run_demo checks the session folder, and touches an earlier session there only
                // when the recording starts.
                parsed->record_dir = s->out;
                if (!parsed->can_device.empty()) {
                    // The session keeps its own copy of the CAN description and DBC, so it
                    // replays wherever it goes; the recorded command names the copy.
                    for (std::size_t i = 0; i < command.size(); ++i) {
                        if (command[i] == "--can" && i + 1 < command.size()) command[i + 1] = kSessionCanDevice;
                        else if (command[i].rfind("--can=", 0) == 0)
                            command[i] = std::string("--can=") + kSessionCanDevice;
                    }
                }
                parsed->command = command;
                return run_demo(*parsed);
            }};
}

}  // namespace vergence::app
