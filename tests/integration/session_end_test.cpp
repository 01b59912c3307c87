// Sessions that end early, on real `vergence record` and `vergence demo` processes. SIGINT or
// SIGTERM ends the run before its next frame and closes it as its end would: streams
// complete, session.json with the real duration and frame count, stats.json, no partial
// files, exit 0; the session replays those frames pixel for pixel. A session cut by SIGKILL
// replays what its streams hold, says where they end, and stops there.
#include <gtest/gtest.h>

#include <signal.h>

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kRateHz = 90.0;  // the demo's default display rate
constexpr std::int64_t kCommandFrames = 900'000;  // --duration 10000 at 90 Hz: never reached

json load(const std::string& path) {
    std::ifstream in(path);
    return json::parse(in);
}

std::string script_file(const std::string& dir) {
    const std::string p = dir + "/pad.txt";
    std::ofstream(p) << "0 axis y -0.5\n0.05 axis x 0.4\n0.1 press 1\n0.12 release 1\n0.15 press 3\n0.17 release 3\n";
    return p;
}

std::vector<std::string> record_command(const std::string& dir, const std::string& script, bool frames) {
    std::vector<std::string> a = {vergence_binary(), "record", "--out", dir + "/session", "--duration",
                                  "10000",           "--",     "demo",  "helicopter",     "--controller",
                                  "sim:" + script,   "--size", "32x18", "--headless",     "--out",
                                  dir + "/live"};
    if (!frames) a.push_back("--no-frames");
    return a;
}

ProcessResult vergence(std::vector<std::string> args) {
    args.insert(args.begin(), vergence_binary());
    return run_process(args);
}

std::vector<std::string> part_files(const std::string& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.path().extension() == ".part") out.push_back(e.path().string());
    return out;
}

std::int64_t pngs_in(const std::string& dir) {
    std::int64_t n = 0;
    for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png";
    return n;
}

// The time of a stream line: its first field, seconds with nine decimals, in nanoseconds.
std::int64_t line_time_ns(const std::string& line) {
    long long s = 0, ns = 0;
    EXPECT_EQ(std::sscanf(line.c_str(), "%lld.%9lld", &s, &ns), 2) << line;
    return s * 1'000'000'000LL + ns;
}

// session.json's duration_s as written, in nanoseconds: a JSON number with at most nine
// decimals (whole nanoseconds), read digit by digit; -1 when it is not written so.
std::int64_t duration_ns_as_written(const std::string& session_dir) {
    const std::string text = file_text(session_dir + "/session.json");
    std::smatch m;
    if (!std::regex_search(text, m, std::regex(R"re("duration_s": (\d+)(?:\.(\d{1,9}))?[,\n])re"))) return -1;
    std::string fraction = m[2].str();
    fraction.resize(9, '0');
    return std::stoll(m[1].str()) * 1'000'000'000LL + std::stoll(fraction);
}

// The complete records of a stream file: lines ending with a newline, comments left out.
std::vector<std::string> complete_records(const std::string& path) {
    std::string text = file_text(path);
    text.erase(text.find_last_of('\n') + 1);  // a last line without a newline was being written
    std::vector<std::string> out;
    for (const std::string& l : lines(text))
        if (!l.empty() && l[0] != '#') out.push_back(l);
    return out;
}

class StoppedRun : public ::testing::TestWithParam<int> {
protected:
    const char* name() const { return GetParam() == SIGINT ? "SIGINT" : "SIGTERM"; }
    // Starts the run, and once `written` is there sends the test's signal while it goes on.
    ProcessResult stopped(const std::vector<std::string>& argv, const std::string& written) const {
        BackgroundProcess p(argv);
        if (!wait_until([&] { return fs::exists(written); })) return p.wait();  // it ended (or never started) first
        p.signal(GetParam());
        return p.wait();
    }
};

TEST_P(StoppedRun, ARecordingClosesAsAtItsEndAndReplaysTheFramesItRan) {
    const std::string dir = scratch_dir(std::string("stopped_record_") + name());
    // Some frames are written; then the signal comes while the run goes on.
    const ProcessResult r = stopped(record_command(dir, script_file(dir), true), dir + "/live/frame_00020.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;

    const json stats = load(dir + "/live/stats.json");
    const std::int64_t frames = stats["frames"].get<std::int64_t>();
    EXPECT_GT(frames, 20);
    EXPECT_LT(frames, kCommandFrames);
    EXPECT_EQ(stats["per_frame"].size(), static_cast<std::size_t>(frames));
    EXPECT_EQ(stats["stopped_by"], name());
    EXPECT_NE(r.err.find("vergence: stopped by " + std::string(name()) + " at frame " + std::to_string(frames) +
                         " of " + std::to_string(kCommandFrames)),
              std::string::npos)
        << r.err;
    // Every frame that ran is there, complete, and nothing else; no file was left half written.
    EXPECT_EQ(pngs_in(dir + "/live"), frames);
    char last[48];
    std::snprintf(last, sizeof last, "/live/frame_%05" PRId64 ".png", frames - 1);
    EXPECT_TRUE(fs::exists(dir + last));
    EXPECT_EQ(part_files(dir), std::vector<std::string>{});

    // session.json: the frames run and their duration, the last frame's display time.
    const json session = load(dir + "/session/session.json");
    EXPECT_EQ(session["frames"].get<std::int64_t>(), frames);
    // duration_s is the last frame's display time on the virtual clock, slot `frames` of the
    // 90 Hz grid (docs/FORMATS.md), exactly: written to the nanosecond, and read back so.
    const std::int64_t last_display_ns = std::llround(frames * 1e9 / kRateHz);
    EXPECT_EQ(duration_ns_as_written(dir + "/session"), last_display_ns);
    EXPECT_EQ(std::llround(session["duration_s"].get<double>() * 1e9), last_display_ns);
    // Each stream ends with a whole record.
    for (const char* stream : {"head.tum", "head.velocity", "controller.hid"}) {
        const std::string text = file_text(dir + "/session/" + stream);
        ASSERT_FALSE(text.empty()) << stream;
        EXPECT_EQ(text.back(), '\n') << stream;
    }
    // The head was recorded up to the last frame's slot: the tracker's 1 kHz samples reach
    // (frames - 1) / 90 s, the time the last frame began (at most 1 ms before it).
    const auto head = complete_records(dir + "/session/head.tum");
    const std::int64_t last_frame_start = std::llround((frames - 1) * 1e9 / kRateHz);
    EXPECT_LE(line_time_ns(head.back()), last_frame_start);
    EXPECT_GT(line_time_ns(head.back()), last_frame_start - 1'000'000);

    // The session replays: the frames that ran, pixel for pixel, and says nothing of a cut.
    const auto rp = vergence({"replay", dir + "/session", "--max-speed", "--no-frames", "--out", dir + "/replay"});
    ASSERT_EQ(rp.exit_code, 0) << rp.err;
    EXPECT_EQ(rp.err.find("cut short"), std::string::npos) << rp.err;
    EXPECT_EQ(load(dir + "/replay/stats.json")["frame_hashes"], stats["frame_hashes"]);
}

TEST_P(StoppedRun, ADemoWritesItsStatsAndLeavesNoPartialFrame) {
    const std::string dir = scratch_dir(std::string("stopped_demo_") + name());
    const ProcessResult r = stopped({vergence_binary(), "demo", "lod", "--size", "32x18", "--headless", "--frames",
                                     "1000000", "--out", dir + "/out"},
                                    dir + "/out/frame_00010.png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json stats = load(dir + "/out/stats.json");
    const std::int64_t frames = stats["frames"].get<std::int64_t>();
    EXPECT_GT(frames, 10);
    EXPECT_EQ(stats["stopped_by"], name());
    EXPECT_EQ(pngs_in(dir + "/out"), frames);
    EXPECT_EQ(part_files(dir), std::vector<std::string>{});
    // The summary is printed as at any end.
    EXPECT_NE(r.out.find("vergence: " + std::to_string(frames) + " frames of lod"), std::string::npos) << r.out;
}

// 1139 frames at 90 Hz end at llround(1139e9 / 90) ns = 12.655555556 s (1139 / 90 =
// 12.6555...). Multiplied by 1e-9 those nanoseconds are the double printed 12.655555556000001.
TEST(SessionEnd, TheDurationIsWrittenAsTheNanosecondItIs) {
    const std::string dir = scratch_dir("session_duration");
    const auto r = vergence({"record", "--out", dir + "/session", "--", "demo", "helicopter", "--headless",
                             "--no-render", "--frames", "1139", "--out", dir + "/live"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(file_text(dir + "/session/session.json").find("\"duration_s\": 12.655555556,"), std::string::npos)
        << file_text(dir + "/session/session.json");
    EXPECT_EQ(duration_ns_as_written(dir + "/session"), 12'655'555'556);
}

INSTANTIATE_TEST_SUITE_P(Signals, StoppedRun, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& i) {
                             return i.param == SIGINT ? "SIGINT" : "SIGTERM";
                         });

// SIGKILL leaves session.json without its end (duration_s 0) and the command's frame count.
// The replay finds where the streams end and replays the frames whose display time they
// cover, instead of the command's 900,000 with the head frozen.
TEST(KilledRecording, ReplaysWhatItsStreamsHoldSaysWhereTheyEndAndStopsThere) {
    const std::string dir = scratch_dir("killed_record");
    const std::string script = script_file(dir);
    {
        BackgroundProcess p(record_command(dir, script, false));
        ASSERT_TRUE(p.started());
        ASSERT_TRUE(wait_until([&] {
            std::ifstream in(dir + "/session/head.tum", std::ios::ate);
            return in && in.tellg() > 60'000;
        })) << p.wait().err;
        p.signal(SIGKILL);
        EXPECT_EQ(p.wait().signal, SIGKILL);
    }
    EXPECT_EQ(load(dir + "/session/session.json")["duration_s"].get<double>(), 0.0);

    // Where the head stream ends: its last pose with a whole line in both files (a pose
    // whose velocity line was never written was cut between the two).
    const auto poses = complete_records(dir + "/session/head.tum");
    const auto velocities = complete_records(dir + "/session/head.velocity");
    ASSERT_FALSE(velocities.empty());
    ASSERT_TRUE(poses.size() == velocities.size() || poses.size() == velocities.size() + 1);
    const std::int64_t end_ns = line_time_ns(velocities.back());
    EXPECT_EQ(end_ns, line_time_ns(poses[velocities.size() - 1]));
    // Frame n is shown at (n + 1) / 90 s: those up to the end are replayed.
    const std::int64_t frames = end_ns * 90 / 1'000'000'000;
    ASSERT_GT(frames, 20);

    const auto cut = vergence({"replay", dir + "/session", "--max-speed", "--no-frames", "--write-expected",
                               dir + "/cut.json", "--out", dir + "/replay"});
    ASSERT_EQ(cut.exit_code, 0) << cut.err;
    char warning[160];
    std::snprintf(warning, sizeof warning,
                  "vergence: warning: head.tum ends at %.3f s; the session was cut short: replaying %" PRId64
                  " frames\n",
                  end_ns / 1e9, frames);
    const auto at = cut.err.find(warning);
    EXPECT_NE(at, std::string::npos) << cut.err;
    EXPECT_EQ(cut.err.find("cut short", at + std::strlen(warning)), std::string::npos) << "said once: " << cut.err;
    const json replayed = load(dir + "/cut.json");
    ASSERT_EQ(replayed["frames"].size(), static_cast<std::size_t>(frames));

    // The poses replayed are the recorded ones: the same command recorded to its end at
    // that many frames replays to the same outputs, frame for frame.
    const auto full = vergence({"record", "--out", dir + "/full", "--", "demo", "helicopter", "--controller",
                                "sim:" + script, "--size", "32x18", "--no-frames", "--headless", "--frames",
                                std::to_string(frames), "--out", dir + "/full_live"});
    ASSERT_EQ(full.exit_code, 0) << full.err;
    const auto again = vergence({"replay", dir + "/full", "--max-speed", "--no-frames", "--write-expected",
                                 dir + "/full.json", "--out", dir + "/full_replay"});
    ASSERT_EQ(again.exit_code, 0) << again.err;
    const json whole = load(dir + "/full.json");
    ASSERT_EQ(whole["frames"].size(), replayed["frames"].size());
    for (std::size_t n = 0; n < whole["frames"].size(); ++n)
        ASSERT_EQ(replayed["frames"][n], whole["frames"][n]) << "frame " << n;
    // The head moved to the end: the last frame's pose is not the one before it.
    EXPECT_NE(replayed["frames"][frames - 1]["head"]["position"], replayed["frames"][frames - 2]["head"]["position"]);
}

}  // namespace
}  // namespace vergence::test
