// The vergence command line: demo, rig, record, replay, devices, hid-decode, can-decode, skin
// and pick, one file each (app/commands.h). Bad input prints one line on stderr and exits 2.
#include <malloc.h>

#include <cstdlib>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli_flags.h"
#include "app/commands.h"
#include "app/options.h"
#include "base/version.h"

int main(int argc, char** argv) {
    using namespace vergence;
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

    CLI::App cli{"Vergence: stereoscopic VR runtime with real device I/O"};
    cli.set_version_flag("--version", std::string("vergence ") + kVersion);
    cli.require_subcommand(0, 1);
    // In this order in --help.
    const std::vector<app::Command> commands = {
        app::add_demo_command(cli),       app::add_rig_command(cli),     app::add_record_command(cli),
        app::add_replay_command(cli),     app::add_devices_command(cli), app::add_hid_decode_command(cli),
        app::add_can_decode_command(cli), app::add_skin_command(cli),    app::add_pick_command(cli)};

    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return cli.exit(e);  // --help, --version
        return app::fail(app::one_line(e.what()) + " (see vergence --help)");
    }
    for (const app::Command& c : commands)
        if (*c.app) return c.run();
    return app::fail(
        "a command is needed: demo, rig, record, replay, devices, hid-decode, can-decode, skin or pick (see vergence "
        "--help)");
}
