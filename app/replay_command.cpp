// `vergence replay DIR [--speed X | --max-speed] [--check FILE] [--write-expected FILE]
// [demo flags]`: a recorded demo session run again with every device replayed from its
// streams, to the session's end (record and replay for any program:
// application/record_replay.cpp).
#include <memory>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/demo_command.h"

namespace vergence::app {

using namespace vergence::application;

Command add_replay_command(CLI::App& cli) {
    auto f = std::make_shared<ReplayFlags>();
    auto* rp = add_replay_flags(cli, *f, "Replay a recorded session through the same drivers: replay DIR [demo flags]");
    return {rp, [f, rp] { return run_replay(*f, rp->remaining(), "demo", parse_demo_run); }};
}

}  // namespace vergence::app
