// vergence::run: an application's own command line (run, record, replay), parsed with the
// run's flags, and the process set up as the vergence executable sets itself up.
#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "application/application.h"
#include "application/run_options.h"
#include "base/version.h"

namespace vergence {
namespace application {

void configure_process() {
    // Frame-sized buffers (ours and llvmpipe's) come from the heap and are reused: glibc
    // would otherwise map fresh pages for each one every frame, and page faults are costly
    // (on this project's virtual machines they cost more than the rendering).
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    // Mesa's GL thread takes the driver's work (llvmpipe's vertex stage included) off the
    // frame loop's thread, as a hardware driver's own thread would. The user's setting wins.
    if (!std::getenv("mesa_glthread")) {
        setenv("mesa_glthread", "true", 0);
        // Mesa announces every option set from the environment on stderr; "silent" stops it.
        setenv("MESA_DEBUG", "silent", 0);
    }
}

}  // namespace application

int run(Application& app, int argc, char** argv) {
    using namespace application;
    configure_process();
    const std::string name = app.name();
    set_program_name(name);
    const std::string command = argc > 1 ? argv[1] : "";
    // The run's own flags and the application's (a session keeps both: its command is this
    // program's name and its flags).
    const ParseRun parse = [&app](const std::vector<std::string>& words, const std::string& context,
                                  const std::vector<std::string>& typed) -> Result<PreparedRun> {
        auto o = parse_run_words(
            std::vector<std::string>(words.begin() + 1, words.end()), context, typed,
            [&app](CLI::App& d) { app.add_options(d); }, [&app] { return app.check_options(); });
        if (!o) return o.error();
        return PreparedRun{std::move(*o), nullptr, &app};
    };
    auto parse_error = [&name](const CLI::App& cli, const CLI::ParseError& e) {
        return fail(one_line(e.what()) + " (see " + name + " " + (cli.get_name().empty() ? "" : cli.get_name() + " ") +
                    "--help)");
    };

    // record and replay come first; their own flags, then the run's (after --, or as they come).
    if (command == "record" || command == "replay") {
        CLI::App cli{name + ": a stereoscopic application on Vergence " + kVersion};
        RecordFlags record;
        ReplayFlags replay;
        CLI::App* sub =
            command == "record"
                ? add_record_flags(cli, record,
                                   "Record every device's stream while " + name +
                                       " runs: record --out DIR [--duration S] [--] [flags]")
                : add_replay_flags(cli, replay,
                                   "Replay a recorded session of " + name + " through the same drivers: replay DIR");
        sub->allow_extras();
        // The words after a "--" are the run's as they stand; before it, record's or replay's
        // own and then the run's, in the order given (CLI11 keeps the words it does not know).
        std::vector<std::string> words(argv + 1, argv + argc), after;
        if (auto dashes = std::find(words.begin(), words.end(), "--"); dashes != words.end()) {
            after.assign(dashes + 1, words.end());
            words.erase(dashes, words.end());
        }
        try {
            cli.parse(std::vector<std::string>(words.rbegin(), words.rend()));  // CLI11 takes them last first
        } catch (const CLI::ParseError& e) {
            if (e.get_exit_code() == 0) return cli.exit(e);  // --help
            return parse_error(*sub, e);
        }
        std::vector<std::string> flags = sub->remaining();
        flags.insert(flags.end(), after.begin(), after.end());
        if (command == "replay") return run_replay(replay, flags, name, parse);
        record.command = {name};
        record.command.insert(record.command.end(), flags.begin(), flags.end());
        return run_record(record, parse);
    }

    CLI::App cli{name + ": a stereoscopic application on Vergence " + kVersion};
    cli.set_version_flag("--version", name + " (Vergence " + std::string(kVersion) + ")");
    cli.footer("Also: " + name + " record --out DIR [--duration S] [--] [flags]   (" + name +
               " record --help)\n      " + name +
               " replay DIR [--check FILE] [--write-expected FILE] [--speed X | --max-speed] [flags]");
    RunOptions options;
    RunFlags flags;
    add_run_options(cli, options, flags);
    app.add_options(cli);
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return cli.exit(e);  // --help, --version
        for (int i = 2; i < argc; ++i)
            if (std::string(argv[i]) == "record" || std::string(argv[i]) == "replay")
                return fail(one_line(e.what()) + " (record and replay come first: " + name + " " + argv[i] +
                            " ... [flags])");
        return parse_error(cli, e);
    }
    if (auto s = finish_run_options(options, flags, flags.update_rate->count() > 0); !s) return fail(s.error().message);
    if (auto s = app.check_options(); !s) return fail(s.error().message);
    return run_application(app, options);
}

}  // namespace vergence
