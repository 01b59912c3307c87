// The vergence command line: demo, rig, record, replay, devices, hid-decode, can-decode, skin,
// pick and xr-info, one file each (app/commands.h). Bad input prints one line on stderr and exits 2.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "application/cli_flags.h"
#include "application/options.h"
#include "application/run_options.h"
#include "base/version.h"

int main(int argc, char** argv) {
    using namespace vergence;
    application::configure_process();

    CLI::App cli{"Vergence: stereoscopic VR runtime with real device I/O"};
    cli.set_version_flag("--version", std::string("vergence ") + kVersion);
    cli.require_subcommand(0, 1);
    // In this order in --help.
    const std::vector<app::Command> commands = {app::add_demo_command(cli),       app::add_rig_command(cli),
                                                app::add_record_command(cli),     app::add_replay_command(cli),
                                                app::add_devices_command(cli),    app::add_hid_decode_command(cli),
                                                app::add_can_decode_command(cli), app::add_skin_command(cli),
                                                app::add_pick_command(cli),       app::add_xr_info_command(cli)};

    try {
        cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return cli.exit(e);  // --help, --version
        return application::fail(application::one_line(e.what()) + " (see vergence --help)");
    }
    for (const app::Command& c : commands)
        if (*c.app) return c.run();
    return application::fail(
        "a command is needed: demo, rig, record, replay, devices, hid-decode, can-decode, skin, pick or xr-info "
        "(see vergence --help)");
}
