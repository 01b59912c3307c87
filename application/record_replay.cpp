// record and replay for any program (the vergence executable's demo, a user's application):
// `record --out DIR [--duration S] [--] RUN...` runs with every device's stream going into a
// session folder, which keeps the run command; `replay DIR [...]` runs that command again with
// every device replayed from its streams, to the session's end (the run itself is
// run_application, run.cpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "application/run_devices.h"
#include "application/run_options.h"
#include "base/clock.h"
#include "devices/record/session.h"
#include "devices/replay/replay_source.h"

namespace vergence::application {

CLI::App* add_record_flags(CLI::App& cli, RecordFlags& f, const std::string& usage) {
    auto* rec = cli.add_subcommand("record", usage);
    rec->add_option("--out", f.out, "Session folder to write")->required();
    f.duration_option = f.numbers.number(*rec, "--duration", f.duration, {0, 1e9, "s", true},
                                         "Seconds to record, rounded up to whole frames (sets --frames)");
    return rec;
}

int run_record(RecordFlags& f, const ParseRun& parse) {
    if (auto st = f.numbers.check(); !st) return fail(st.error().message);
    std::vector<std::string>& command = f.command;
    auto parsed = parse(command, "record", command);
    if (!parsed) return fail(parsed.error().message);
    RunOptions& o = parsed->options;
    if (f.duration) {
        auto frames =
            frames_for_duration("record --duration " + f.duration_option->as<std::string>(), *f.duration, o.rate_hz);
        if (!frames) return fail(frames.error().message);
        o.frames = *frames;
        command.push_back("--frames");
        command.push_back(std::to_string(o.frames));
    }
    // run_application checks the session folder, and touches an earlier session there only
    // when the recording starts.
    o.record_dir = f.out;
    if (!o.can_device.empty()) {
        // The session keeps its own copy of the CAN description and DBC, so it replays
        // wherever it goes; the recorded command names the copy.
        for (std::size_t i = 0; i < command.size(); ++i) {
            if (command[i] == "--can" && i + 1 < command.size()) command[i + 1] = kSessionCanDevice;
            else if (command[i].rfind("--can=", 0) == 0) command[i] = std::string("--can=") + kSessionCanDevice;
        }
    }
    // A cluster's session replays on one machine (the frames are the same): the recorded
    // command leaves --cluster out, and `mpirun ... replay DIR --cluster` gives it back.
    std::erase(command, std::string("--cluster"));
    o.command = command;
    return run_application(*parsed->app, o);
}

CLI::App* add_replay_flags(CLI::App& cli, ReplayFlags& f, const std::string& usage) {
    auto* rp = cli.add_subcommand("replay", usage);
    rp->add_option("session", f.dir, "The session folder")->required();
    auto* sp = f.numbers.number(*rp, "--speed", f.speed, {0.01, 1000, "times real time"},
                                "Replay at this many times real time (default 1)");
    auto* ms = rp->add_flag("--max-speed", f.max_speed, "Replay as fast as the machine allows");
    sp->excludes(ms);
    rp->add_option("--check", f.check_file,
                   "Compare each frame's outputs with this file; exit 1 at the first difference");
    rp->add_option("--write-expected", f.expected_out, "Write each frame's outputs to this file");
    rp->allow_extras();
    return rp;
}

int run_replay(const ReplayFlags& f, const std::vector<std::string>& typed, const std::string& program,
               const ParseRun& parse) {
    if (auto s = f.numbers.check(); !s) return fail(s.error().message);
    if (auto s = check_session_folder("replay " + f.dir, f.dir); !s) return fail(s.error().message);
    auto session = devices::record::read_session(f.dir);
    if (!session) return fail(session.error().message);
    std::vector<std::string> words = session->demo;
    // Sessions from before sessions kept their command ran the default demo.
    if (words.empty() && program == "demo") words = {"demo", "helicopter"};
    if (words.empty() || words.front() != program) {
        auto program_name = [](const std::string& w) { return w == "demo" ? "vergence demo" : "'" + w + "'"; };
        const std::string by = words.empty() ? "no program" : program_name(words.front());
        const std::string with = words.empty() || words.front() == "demo" ? "vergence" : words.front();
        return fail("replay " + f.dir + ": the session was recorded by " + by + ", not by " + program_name(program) +
                    ": replay it with that program (" + with + " replay " + f.dir + ")");
    }
    words.insert(words.end(), typed.begin(), typed.end());
    auto parsed = parse(words, "replay", typed);
    if (!parsed) return fail(parsed.error().message);
    RunOptions& o = parsed->options;
    o.replay_dir = f.dir;
    // A session's CAN description lives in the session folder.
    if (!o.can_device.empty() && o.can_device.find('/') == std::string::npos) o.can_device = f.dir + "/" + o.can_device;
    o.replay_speed = f.max_speed ? 0.0 : f.speed;
    o.check_expected = f.check_file;
    o.write_expected = f.expected_out;
    // A replay runs to the session's end at its own --rate (run_application), whatever frame
    // count the recorded command had at the recorded rate; --frames given to replay bounds it.
    // A session from before sessions kept their frame count (none, but a duration_s) replays
    // its command's frames.
    if (!names_flag(typed, "--frames") && (session->frames > 0 || !session->finished())) {
        o.frames = 0;
    } else if (o.frames < 0 && session->duration_s > 0) {
        char duration[32];
        std::snprintf(duration, sizeof duration, "%g", session->duration_s);
        auto frames =
            frames_for_duration(f.dir + "/session.json: duration_s " + duration, session->duration_s, o.rate_hz);
        if (!frames) return fail(frames.error().message);
        o.frames = *frames;
    }
    return run_application(*parsed->app, o);
}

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
        std::fprintf(stderr, "%s: warning: %s ends at %s s; the session was cut short: replaying %lld frames\n",
                     program_name(), replay.last_stream().c_str(), when, static_cast<long long>(covered));
    }
    return covered;
}

}  // namespace vergence::application
