// vergence::run: an application's own command line (run, record, replay), parsed with the
// run's flags, and the process set up as the vergence executable sets itself up.
#include <malloc.h>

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

namespace {

// The first run flag given before `record` or `replay`, where it would be lost.
std::string flag_before_command(const CLI::App& cli) {
    for (const CLI::Option* o : cli.get_options())
        if (o->count() > 0 && o->get_name() != "--help" && o->get_name() != "--version") return o->get_name();
    return {};
}

}  // namespace
}  // namespace application

int run(Application& app, int argc, char** argv) {
    using namespace application;
    configure_process();
    const std::string name = app.name();
    CLI::App cli{name + ": a stereoscopic application on Vergence " + kVersion};
    cli.set_version_flag("--version", name + " (Vergence " + std::string(kVersion) + ")");
    cli.require_subcommand(0, 1);
    RunOptions options;
    RunFlags flags;
    add_run_options(cli, options, flags);
    RecordFlags record;
    CLI::App* rec = add_record_flags(
        cli, record,
        "Record every device's stream while " + name + " runs: record --out DIR [--duration S] [-- flags]");
    rec->add_option("command", record.command, "The run's flags, after --");
    ReplayFlags replay;
    CLI::App* rp =
        add_replay_flags(cli, replay, "Replay a recorded session of " + name + " through the same drivers: replay DIR");
    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return cli.exit(e);  // --help, --version
        return fail(one_line(e.what()) + " (see " + name + " --help)");
    }
    // The session's command is this program's name and its run flags.
    const ParseRun parse = [&app, &name](const std::vector<std::string>& words, const std::string& context,
                                         const std::vector<std::string>& typed) -> Result<PreparedRun> {
        auto o = parse_run_words(std::vector<std::string>(words.begin() + 1, words.end()), context, typed);
        if (!o) return o.error();
        return PreparedRun{std::move(*o), nullptr, &app};
    };
    if (*rec || *rp) {
        if (const std::string flag = flag_before_command(cli); !flag.empty())
            return fail(flag + " before '" + (*rec ? "record" : "replay") + "': give the run's flags after it (" +
                        name + (*rec ? " record --out DIR -- " : " replay DIR ") + flag + " ...)");
    }
    if (*rec) {
        record.command.insert(record.command.begin(), name);
        return run_record(record, parse);
    }
    if (*rp) return run_replay(replay, rp->remaining(), name, parse);
    if (auto s = finish_run_options(options, flags, flags.update_rate->count() > 0); !s) return fail(s.error().message);
    return run_application(app, options);
}

}  // namespace vergence
