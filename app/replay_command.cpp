// `vergence replay DIR [--speed X | --max-speed] [--check FILE] [--write-expected FILE]
// [demo flags]`: a recorded session's demo command run again with every device replayed
// from its streams (the run itself is the demo's, demo_run.cpp), to the session's end.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli_flags.h"
#include "app/commands.h"
#include "app/demo_devices.h"
#include "app/demo_options.h"
#include "base/clock.h"
#include "devices/record/session.h"
#include "devices/replay/replay_source.h"

namespace vergence::app {
namespace {

struct ReplayFlags {
    std::string dir, check_file, expected_out;
    double speed = 1.0;
    bool max_speed = false;
    NumericFlags numbers;
};

int run_replay(const ReplayFlags& f, const std::vector<std::string>& typed) {
    if (auto s = f.numbers.check(); !s) return fail(s.error().message);
    if (auto s = check_session_folder("replay " + f.dir, f.dir); !s) return fail(s.error().message);
    auto session = devices::record::read_session(f.dir);
    if (!session) return fail(session.error().message);
    std::vector<std::string> words = session->demo;
    if (words.empty()) words = {"demo", "helicopter"};
    words.insert(words.end(), typed.begin(), typed.end());
    auto parsed = parse_demo_command(words, "replay", typed);
    if (!parsed) return fail(parsed.error().message);
    parsed->replay_dir = f.dir;
    // A session's CAN description lives in the session folder.
    if (!parsed->can_device.empty() && parsed->can_device.find('/') == std::string::npos)
        parsed->can_device = f.dir + "/" + parsed->can_device;
    parsed->replay_speed = f.max_speed ? 0.0 : f.speed;
    parsed->check_expected = f.check_file;
    parsed->write_expected = f.expected_out;
    // A replay runs to the session's end at its own --rate (run_demo), whatever frame count
    // the recorded command had at the recorded rate; --frames given to replay bounds it.
    // A session from before sessions kept their frame count (none, but a duration_s)
    // replays its command's frames.
    if (!names_flag(typed, "--frames") && (session->frames > 0 || !session->finished())) {
        parsed->frames = 0;
    } else if (parsed->frames < 0 && session->duration_s > 0) {
        char duration[32];
        std::snprintf(duration, sizeof duration, "%g", session->duration_s);
        auto frames =
            frames_for_duration(f.dir + "/session.json: duration_s " + duration, session->duration_s, parsed->rate_hz);
        if (!frames) return fail(frames.error().message);
        parsed->frames = *frames;
    }
    return run_demo(*parsed);
}

}  // namespace

Result<std::int64_t> replay_frames(const devices::replay::ReplaySource& replay, std::int64_t frames, double rate_hz,
                                   const std::string& dir) {
    const devices::record::Session& s = replay.session();
    if (s.finished() && s.frames == 0) return frames;
    const Time end = s.finished() ? from_seconds(s.duration_s) : replay.duration();
    const std::int64_t covered = grid_ticks_until(0, end, rate_hz) - 1;
    const std::string ends = devices::record::format_seconds(end) + " s";
    if (covered == 0 && !s.finished())
        return Error{replay.last_stream() + " ends at " + ends +
                     ": the session was cut short before its first frame was shown; there is nothing to replay"};
    if (covered == 0) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "ends at %s, before the first frame at --rate %g is shown (at %.9g s); "
                      "nothing to replay at this rate: give a higher --rate",
                      ends.c_str(), rate_hz, 1 / rate_hz);
        return Error{dir + "/session.json: the session " + buf};
    }
    if (frames != 0 && frames <= covered) return frames;
    if (covered > kMaxFrames) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      " at %g Hz: %lld frames to the session's end at %s; a run has 1 to %lld frames: "
                      "give --frames or a lower --rate",
                      rate_hz, static_cast<long long>(covered), ends.c_str(), static_cast<long long>(kMaxFrames));
        return Error{"replay " + dir + buf};
    }
    if (!s.finished()) {
        char when[32];
        std::snprintf(when, sizeof when, "%.3f", to_seconds(end));
        std::fprintf(stderr, "vergence: warning: %s ends at %s s; the session was cut short: replaying %lld frames\n",
                     replay.last_stream().c_str(), when, static_cast<long long>(covered));
    }
    return covered;
}

Command add_replay_command(CLI::App& cli) {
    auto f = std::make_shared<ReplayFlags>();
    auto* rp =
        cli.add_subcommand("replay", "Replay a recorded session through the same drivers: replay DIR [demo flags]");
    rp->add_option("session", f->dir, "The session folder")->required();
    auto* sp = f->numbers.number(*rp, "--speed", f->speed, {0.01, 1000, "times real time"},
                                 "Replay at this many times real time (default 1)");
    auto* ms = rp->add_flag("--max-speed", f->max_speed, "Replay as fast as the machine allows");
    sp->excludes(ms);
    rp->add_option("--check", f->check_file,
                   "Compare each frame's outputs with this file; exit 1 at the first difference");
    rp->add_option("--write-expected", f->expected_out, "Write each frame's outputs to this file");
    rp->allow_extras();
    return {rp, [f, rp] { return run_replay(*f, rp->remaining()); }};
}

}  // namespace vergence::app
