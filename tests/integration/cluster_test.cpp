// Clusters (`mpirun -n N vergence ... --display FILE --cluster`), run here on one machine with
// Open MPI's mpirun: with 1, 2 and 4 ranks every screen's frames are bit for bit the frames the
// one-machine path draws of that screen, with the same update (steps, display times) on every
// rank; a rank killed mid-run or unable to open its output ends the job with a message naming
// it; a file whose nodes are not the job's ranks is refused; a cluster's recording replays on
// one machine. The scene is the pick demo with a tracked hand that grabs and drags (its
// behaviours, picking and animation all run on every rank from the master's inputs).
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

json read_json(const std::string& path) {
    std::ifstream in(path);
    return json::parse(in);
}

std::vector<std::string> mpirun(int ranks, std::vector<std::string> args) {
    std::vector<std::string> argv = {VERGENCE_MPIRUN, "--oversubscribe", "-n", std::to_string(ranks),
                                     vergence_binary()};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
}

// Four tiles of a 0.6 m x 0.34 m wall at z = 0 (the desk's screen, cut in four), on `nodes`
// ranks: tile i on node i * nodes / 4.
const char* kTiles[] = {"lower-left", "lower-right", "upper-left", "upper-right"};
std::string tiled_wall(const std::string& dir, int nodes) {
    const double corners[4][2] = {{-0.3, -0.17}, {0.0, -0.17}, {-0.3, 0.0}, {0.0, 0.0}};
    std::string screens;
    for (int i = 0; i < 4; ++i) {
        const double x = corners[i][0], y = corners[i][1];
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      R"(%s{"name": "%s", "lower_left": [%g, %g, 0], "lower_right": [%g, %g, 0], )"
                      R"("upper_left": [%g, %g, 0], "size": [48, 27], "mode": "anaglyph", "node": %d})",
                      i ? ", " : "", kTiles[i], x, y, x + 0.3, y, x, y + 0.17, i * nodes / 4);
        screens += buf;
    }
    const std::string path = dir + "/wall-" + std::to_string(nodes) + ".json";
    std::ofstream(path) << R"({"screens": [)" << screens << R"(], "head": [0.05, 0.02, 0.65]})";
    return path;
}

std::vector<std::string> pick_run(const std::string& display, const std::string& out) {
    const std::string ex = source_dir() + "/examples/interaction/";
    return {"demo",
            "pick",
            "--display",
            display,
            "--hand",
            "sim:" + ex + "hand.tum",
            "--controller",
            "sim:" + ex + "buttons.txt",
            "--tracker",
            "sim:orbit",
            "--rate",
            "30",
            "--frames",
            "105",
            "--headless",
            "--out",
            out};
}

// What a screen's stats say of the update and the pixels, frame by frame.
struct ScreenRun {
    json hashes, display_times, steps, interaction;
    std::int64_t fixed_steps = 0;
};
ScreenRun screen_run(const std::string& dir, const std::string& screen) {
    const json s = read_json(dir + "/" + screen + "/stats.json");
    ScreenRun r;
    r.hashes = s["frame_hashes"];
    r.display_times = json::array();
    r.steps = json::array();
    for (const json& f : s["per_frame"]) {
        r.display_times.push_back(f["display_time_ns"]);
        r.steps.push_back(f["fixed_steps"]);
    }
    r.fixed_steps = s["fixed_steps"];
    r.interaction = s["interaction"];
    return r;
}

class ClusterRun : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new std::string(scratch_dir("cluster_" + std::to_string(::getpid())));
        const auto one = run_process([] {
            std::vector<std::string> a = {vergence_binary()};
            const auto r = pick_run(tiled_wall(*dir_, 4), *dir_ + "/one");
            a.insert(a.end(), r.begin(), r.end());
            return a;
        }());
        ASSERT_EQ(one.exit_code, 0) << one.err;
    }
    static void TearDownTestSuite() {
        delete dir_;
        dir_ = nullptr;
    }
    static std::string* dir_;
};
std::string* ClusterRun::dir_ = nullptr;

class ClusterRanks : public ClusterRun, public ::testing::WithParamInterface<int> {};

TEST_P(ClusterRanks, EveryScreenDrawsTheOneMachineFramesWithTheSameUpdate) {
    ASSERT_NE(dir_, nullptr);
    const int n = GetParam();
    const std::string out = *dir_ + "/ranks-" + std::to_string(n);
    const auto r = run_process(mpirun(n,
                                      [&] {
                                          auto a = pick_run(tiled_wall(*dir_, n), out);
                                          a.push_back("--cluster");
                                          return a;
                                      }()),
                               mpirun_env());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("cluster: " + std::to_string(n) + " ranks"), std::string::npos) << r.out;
    for (const char* screen : kTiles) {
        const ScreenRun want = screen_run(*dir_ + "/one", screen), got = screen_run(out, screen);
        ASSERT_EQ(want.hashes.size(), 105u);
        EXPECT_EQ(got.hashes, want.hashes) << screen;
        EXPECT_EQ(got.display_times, want.display_times) << screen;
        EXPECT_EQ(got.steps, want.steps) << screen;
        EXPECT_EQ(got.fixed_steps, want.fixed_steps) << screen;
        // The hand grabbed the cube and let it go on every rank as on one machine, leaving it
        // where it did.
        ASSERT_EQ(want.interaction["events"].size(), 2u) << want.interaction;
        EXPECT_EQ(got.interaction, want.interaction) << screen;
        // Something moves in every tile (the orbiting head at least): the frames differ.
        EXPECT_NE(want.hashes.front(), want.hashes.back()) << screen;
        EXPECT_EQ(file_text(out + "/" + screen + "/frame_00104.png"),
                  file_text(*dir_ + "/one/" + screen + "/frame_00104.png"))
            << screen;
    }
}

INSTANTIATE_TEST_SUITE_P(Ranks, ClusterRanks, ::testing::Values(1, 2, 4));

// The rank's process: the vergence under mpirun whose environment names that rank.
int rank_pid(int rank) {
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
        const std::string pid = e.path().filename().string();
        if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
        const std::string cmd = file_text(e.path().string() + "/cmdline");
        if (cmd.find("--cluster") == std::string::npos || cmd.find("cluster_kill") == std::string::npos) continue;
        const std::string env = file_text(e.path().string() + "/environ");
        if (env.find("OMPI_COMM_WORLD_RANK=" + std::to_string(rank) + '\0') != std::string::npos) return std::stoi(pid);
    }
    return -1;
}

TEST(Cluster, ARankKilledMidRunEndsTheWholeJobNamingTheRank) {
    const std::string dir = scratch_dir("cluster_kill");
    BackgroundProcess job(mpirun(2, {"demo", "helicopter", "--display", tiled_wall(dir, 2), "--cluster", "--frames",
                                     "1000000", "--headless", "--out", dir + "/out"}),
                          mpirun_env());
    ASSERT_TRUE(job.started());
    // Once rank 1 has drawn, it is killed.
    ASSERT_TRUE(wait_until([&] { return std::filesystem::exists(dir + "/out/upper-right/frame_00002.png"); }, 60));
    const int pid = rank_pid(1);
    ASSERT_GT(pid, 0);
    const auto killed = std::chrono::steady_clock::now();
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    const ProcessResult r = job.wait();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
    EXPECT_NE(r.exit_code, 0);
    EXPECT_LT(seconds, 30.0) << "the job went on without its rank";
    EXPECT_NE(r.err.find("rank 1"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("signal 9"), std::string::npos) << r.err;
}

TEST(Cluster, ARankThatCannotOpenItsOutputEndsTheJobCleanly) {
    const std::string dir = scratch_dir("cluster_output");
    std::filesystem::create_directories(dir + "/out");
    std::ofstream(dir + "/out/upper-left") << "a file where rank 1's folder goes\n";
    const auto r = run_process(mpirun(2, {"demo", "helicopter", "--display", tiled_wall(dir, 2), "--cluster",
                                          "--frames", "3", "--headless", "--out", dir + "/out"}),
                               mpirun_env());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("rank 1 of 2"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("upper-left is a file"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("rank 0 of 2"), std::string::npos) << r.err;  // the master says why it ends
    // Nothing started: no rank left frames or folders of its own.
    EXPECT_FALSE(std::filesystem::exists(dir + "/out/lower-left"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/out/upper-right"));

    // The same as a recording: the master's new session folder goes too.
    std::vector<std::string> args = {
        "record",           "--out",     dir + "/session", "--", "demo",       "helicopter", "--display",
        tiled_wall(dir, 2), "--cluster", "--frames",       "3",  "--headless", "--out",      dir + "/out"};
    const auto rec = run_process(mpirun(2, args), mpirun_env());
    EXPECT_NE(rec.exit_code, 0);
    EXPECT_NE(rec.err.find("upper-left is a file"), std::string::npos) << rec.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/session"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/out/lower-left"));
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/out/upper-left"));  // the user's file stays
}

TEST(Cluster, AFileWhoseNodesAreNotTheJobsRanksIsRefusedOnEveryRank) {
    const std::string dir = scratch_dir("cluster_nodes");
    const auto r = run_process(mpirun(2, {"demo", "helicopter", "--display", tiled_wall(dir, 4), "--cluster",
                                          "--frames", "3", "--headless", "--out", dir + "/out"}),
                               mpirun_env());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("its screens are for 4 node(s)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("mpirun -n 4"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}

TEST(Cluster, RecordsOnTheMasterAndTheSessionReplaysOnOneMachine) {
    const std::string dir = scratch_dir("cluster_record");
    const std::string wall = tiled_wall(dir, 2);
    std::vector<std::string> args = {"record", "--out", dir + "/session", "--"};
    for (const std::string& a : pick_run(wall, dir + "/live")) args.push_back(a);
    args.push_back("--cluster");
    const auto rec = run_process(mpirun(2, args), mpirun_env());
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    const json session = read_json(dir + "/session/session.json");
    EXPECT_EQ(session["command"].dump().find("--cluster"), std::string::npos) << session["command"];
    const auto rp =
        run_process({vergence_binary(), "replay", dir + "/session", "--max-speed", "--out", dir + "/replay"});
    ASSERT_EQ(rp.exit_code, 0) << rp.err;
    for (const char* screen : kTiles)
        EXPECT_EQ(screen_run(dir + "/replay", screen).hashes, screen_run(dir + "/live", screen).hashes) << screen;
}

// Ctrl-C at mpirun (which sends every rank SIGTERM): the master ends as at a normal end and
// tells the others, so every screen's folder holds the same frames and a stats.json that says
// what stopped it.
TEST(Cluster, ASignalEndsEveryRankAsANormalEndWould) {
    const std::string dir = scratch_dir("cluster_signal");
    BackgroundProcess job(mpirun(2, {"demo", "helicopter", "--display", tiled_wall(dir, 2), "--cluster", "--frames",
                                     "1000000", "--headless", "--out", dir + "/out"}),
                          mpirun_env());
    ASSERT_TRUE(job.started());
    ASSERT_TRUE(wait_until([&] { return std::filesystem::exists(dir + "/out/upper-right/frame_00002.png"); }, 60));
    job.signal(SIGINT);
    const ProcessResult r = job.wait();
    json frames;
    for (const char* screen : kTiles) {
        const std::string path = dir + "/out/" + screen + "/stats.json";
        ASSERT_TRUE(std::filesystem::exists(path)) << screen << ": " << r.err;
        const json s = read_json(path);
        EXPECT_EQ(s["stopped_by"], "SIGTERM") << screen;
        if (frames.is_null()) frames = s["frames"];
        EXPECT_EQ(s["frames"], frames) << screen;
        EXPECT_EQ(s["frame_hashes"].size(), frames.get<std::size_t>()) << screen;
    }
    EXPECT_GE(frames.get<int>(), 3);
}

}  // namespace
}  // namespace vergence::test
