// The demo's run command as words, for `record -- demo ...` and `replay` (demo_command.cpp).
#pragma once

#include <string>
#include <vector>

#include "application/run_options.h"
#include "base/result.h"

namespace vergence::app {

// "demo", a scene and the scene's and the run's flags: the scene's application and the run's
// options. `context` starts each error ("record", "replay"); `typed`: the words given on this
// command line (a replay's come after the recorded ones).
Result<application::PreparedRun> parse_demo_run(const std::vector<std::string>& words, const std::string& context,
                                                const std::vector<std::string>& typed);

}  // namespace vergence::app
