// `vergence record --out DIR [--duration S] -- demo ...`: a demo run whose every device stream
// goes into a session folder (record and replay for any program: application/record_replay.cpp).
#include <memory>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/demo_command.h"

namespace vergence::app {

using namespace vergence::application;

Command add_record_command(CLI::App& cli) {
    auto f = std::make_shared<RecordFlags>();
    auto* rec =
        add_record_flags(cli, *f, "Record every device's stream while a demo runs: record --out DIR -- demo ...");
    rec->add_option("command", f->command, "The demo command after --: demo <scene> [demo flags]")->required();
    return {rec, [f] { return run_record(*f, parse_demo_run); }};
}

}  // namespace vergence::app
