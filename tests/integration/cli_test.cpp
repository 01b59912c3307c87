// Every bad argument exits 2 with one line on stderr, and leaves nothing behind.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <regex>
#include <tuple>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

struct BadCase {
    std::vector<std::string> args;
    std::string says;  // a phrase the one line must contain
};

void PrintTo(const BadCase& c, std::ostream* os) {
    *os << "vergence";
    for (const auto& a : c.args) *os << ' ' << a;
}

class BadArguments : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadArguments, ExitTwoWithOneLine) {
    std::vector<std::string> argv = {vergence_binary()};
    argv.insert(argv.end(), GetParam().args.begin(), GetParam().args.end());
    const auto r = run_process(argv, {{"DISPLAY", ""}});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    const auto err_lines = lines(r.err);
    ASSERT_EQ(err_lines.size(), 1u) << r.err;
    EXPECT_EQ(err_lines[0].rfind("vergence: error: ", 0), 0u) << err_lines[0];
    EXPECT_NE(err_lines[0].find(GetParam().says), std::string::npos) << err_lines[0];
    EXPECT_TRUE(r.out.empty()) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Cli, BadArguments,
    ::testing::Values(
        BadCase{{}, "a command is needed"}, BadCase{{"frobnicate"}, "frobnicate"},
        BadCase{{"demo", "nosuch"}, "unknown scene 'nosuch'"},
        BadCase{{"demo", "--stereo", "sbs"}, "unknown output mode 'sbs'; choose one of: side-by-side"},
        BadCase{{"demo", "--size", "640"}, "expected WIDTHxHEIGHT"},
        BadCase{{"demo", "--size", "640x"}, "expected WIDTHxHEIGHT"},
        BadCase{{"demo", "--size", "0x100"},
                "--size 0x100: out of range; expected WIDTHxHEIGHT in pixels, each side 16 to 8192"},
        BadCase{{"demo", "--size", "axb"}, "expected WIDTHxHEIGHT"},
        BadCase{{"demo", "--screen", "0.6,0.3"}, "expected 3 comma-separated numbers"},
        BadCase{{"demo", "--screen", "0.6,-0.3,0.6"},
                "--screen 0.6,-0.3,0.6: H -0.3 is out of range; expected 0.01 to 100 m"},
        BadCase{{"demo", "--ipd", "-3"}, "--ipd"}, BadCase{{"demo", "--ipd", "wide"}, "--ipd"},
        BadCase{{"demo", "--convergence", "0"}, "--convergence"},
        BadCase{{"demo", "--tracker", "sim:nope"}, "unknown tracker 'sim:nope'"},
        BadCase{{"demo", "--rate", "0"}, "--rate"}, BadCase{{"demo", "--frames", "-2"}, "--frames"},
        BadCase{{"demo", "--headless", "--window"}, "excludes"},
        BadCase{{"demo", "--headless", "--stereo", "quad-buffer"}, "use one of: side-by-side"},
        BadCase{{"demo", "--window"}, "no display"}, BadCase{{"demo", "--clock", "sundial"}, "--clock"},
        BadCase{{"hid-decode"}, "source is required"}, BadCase{{"hid-decode", "/nonexistent.bin"}, "/nonexistent.bin"},
        BadCase{{"demo", "--controller", "usb:1"}, "expected sim:SCRIPT"}, BadCase{{"demo", "--bogus"}, "--bogus"},
        BadCase{{"demo", "--out", "/proc/vergence-cannot-be-here"}, "output folder"},
        BadCase{{"rig", "--fov", "-40,40,40,-40"}, "--hmd"},
        BadCase{{"rig", "--hmd", "--fov", "50,40,45,-45"}, "left < right"},
        BadCase{{"rig", "--hmd", "--fov", "-50,40,45"}, "expected 4 comma-separated numbers"},
        BadCase{{"rig", "--near", "0.5", "--far", "0.1"}, "--far must be greater"},
        BadCase{{"rig", "--head", "0,0,-1"}, "in front of the screen"},
        BadCase{{"rig", "--hmd", "--screen", "1,1,1"}, "excludes"},
        BadCase{{"rig", "--display", source_dir() + "/README.md"}, "/README.md: not JSON: "},
        BadCase{{"rig", "--display", source_dir() + "/examples"}, "/examples: it is a directory"},
        BadCase{{"rig", "--display", "/nonexistent/room.json"}, "--display: cannot read /nonexistent/room.json"},
        BadCase{{"rig", "--display", ""}, "--display: expected a display file"},
        BadCase{{"rig", "--display", source_dir() + "/examples/displays/cave.json", "--hmd"}, "--display and --hmd"},
        BadCase{{"rig", "--display", source_dir() + "/examples/displays/cave.json", "--screen", "1,1,1"},
                "--display and --screen"},
        BadCase{{"rig", "--display", source_dir() + "/examples/displays/cave.json", "--head", "0,0,0"},
                "it is 0.000000 m from screen \"floor\""},
        BadCase{{"demo", "--controller", "joystick"}, "expected sim:SCRIPT"},
        BadCase{{"demo", "--controller", "sim:/nonexistent/pad.txt"},
                "controller script: cannot read /nonexistent/pad.txt"},
        BadCase{{"demo", "--tracker", "replay:/nonexistent"}, "not a recorded session"},
        BadCase{{"record", "--", "demo"}, "--out"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--", "rig"}, "expected a demo command"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--duration", "-1", "--", "demo"}, "--duration"},
        BadCase{{"record", "--out", "/proc/vergence-no", "--", "demo"}, "session folder"},
        BadCase{{"replay", "/nonexistent"}, "not a recorded session"}, BadCase{{"replay"}, "session"},
        BadCase{{"devices", "--controller", "sim:/nonexistent"}, "controller script: cannot read /nonexistent"},
        // Numbers: each flag's range means what it says (NaN, infinities, 1e-10 Hz, 1e300
        // frames are refused), and the one line repeats the flag and what was typed.
        BadCase{{"demo", "--rate", "1e-10"}, "--rate 1e-10: out of range; expected 1 to 1000 Hz"},
        BadCase{{"demo", "--rate", "nan"}, "--rate nan: not a number; expected 1 to 1000 Hz"},
        BadCase{{"demo", "--rate", "inf"}, "--rate inf: out of range"},
        BadCase{{"demo", "--rate", "1e400"}, "--rate 1e400: out of range"},
        BadCase{{"demo", "--rate", "90Hz"}, "--rate 90Hz: not a number"},
        BadCase{{"demo", "--rate", "9\n0"}, "--rate 9\\n0: not a number"},  // one line, whatever was typed
        BadCase{{"demo", "--controller", "sim:pad\t\x01.txt"}, "pad\t\\x01.txt"},
        BadCase{{"demo", "--update-rate", "nan"}, "--update-rate nan: not a number; expected 1 to 10000 Hz"},
        BadCase{{"demo", "--update-rate", "0.5"}, "--update-rate 0.5: out of range"},
        // 12 fixed updates at most per frame (FrameLoopConfig): 12 x 90 Hz = 1080 Hz.
        BadCase{{"demo", "--update-rate", "1081"},
                "--update-rate 1081 with --rate 90: at most 12 fixed updates run per frame, so the update rate may be "
                "at most 1080 Hz"},
        BadCase{{"demo", "--rate", "1", "--update-rate", "13"}, "may be at most 12 Hz"},
        // ... and says what to do: 1081 / 12 = 90.0833 Hz.
        BadCase{{"demo", "--update-rate", "1081"}, "give --update-rate 1080 or less, or --rate 90.0833 or more"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--", "demo", "--rate", "5", "--update-rate", "120"},
                "record: --update-rate 120 with --rate 5: at most 12 fixed updates run per frame, so the update rate "
                "may be at most 60 Hz"},
        BadCase{{"demo", "--ipd", "nan"}, "--ipd nan: not a number; expected 0 to 200 mm"},
        BadCase{{"demo", "--ipd", "200.5"}, "--ipd 200.5: out of range"},
        BadCase{{"demo", "--convergence", "inf"}, "--convergence inf: out of range; expected 0.01 to 10000 m"},
        BadCase{{"demo", "--convergence", "1e-300"}, "--convergence 1e-300: out of range"},
        BadCase{{"demo", "--screen", "0.6,nan,0.6"}, "--screen 0.6,nan,0.6: H nan is not a number"},
        BadCase{{"demo", "--screen", "1e300,1,1"}, "--screen 1e300,1,1: W 1e300 is out of range"},
        BadCase{{"demo", "--screen", "0.6,0.3,0.6,1"}, "expected 3 comma-separated numbers W,H,D"},
        BadCase{{"demo", "--size", "0x0"}, "--size 0x0: out of range"},
        BadCase{{"demo", "--size", "-960x540"}, "--size -960x540: out of range"},
        BadCase{{"demo", "--size", "99999999999999999999x540"}, "out of range"},
        BadCase{{"demo", "--size", "8193x16"}, "--size 8193x16: out of range"},
        BadCase{{"demo", "--frames", "1e300"},
                "--frames 1e300: not a whole number; expected a whole number from 0 to 1000000"},
        BadCase{{"demo", "--frames", "1000001"}, "--frames 1000001: out of range"},
        BadCase{{"demo", "--frames", "-2"}, "--frames -2: out of range"},
        BadCase{{"demo", "--frames", "0x10"}, "--frames 0x10: not a whole number"},
        BadCase{{"demo", "sparkler", "--particles", "-5"},
                "--particles -5: out of range; expected a whole number from 1 to 10000000"},
        BadCase{{"demo", "sparkler", "--particles", "18446744073709551611"},
                "--particles 18446744073709551611: out of range"},
        BadCase{{"demo", "sparkler", "--particles", "2.5"}, "--particles 2.5: not a whole number"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--duration", "1e300", "--", "demo"},
                "--duration 1e300: out of range; expected more than 0 and at most 1000000000 s"},
        // 20000 s x 90 Hz = 1800000 frames; with --rate 10, 200000 would do.
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--duration", "20000", "--", "demo"},
                "record --duration 20000: 1800000 frames at 90 Hz; a run has 1 to 1000000 frames (at most 11111.1 s at "
                "this rate)"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--duration", "nan", "--", "demo"},
                "--duration nan: not a number"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--duration", "0", "--", "demo"},
                "--duration 0: out of range; expected more than 0"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--", "demo", "--rate", "nan"},
                "record: --rate nan: not a number"},
        BadCase{{"replay", "/nonexistent", "--speed", "1e-10"},
                "--speed 1e-10: out of range; expected 0.01 to 1000 times real time"},
        BadCase{{"replay", "/nonexistent", "--speed", "nan"}, "--speed nan: not a number"},
        BadCase{{"replay", source_dir() + "/README.md"}, "/README.md: not a recorded session: it is a file"},
        BadCase{{"rig", "--near", "nan"}, "--near nan: not a number; expected 0.001 to 1000 m"},
        BadCase{{"rig", "--near", "0"}, "--near 0: out of range"},
        BadCase{{"rig", "--far", "inf"}, "--far inf: out of range"},
        BadCase{{"rig", "--ipd", "-1"}, "--ipd -1: out of range"},
        BadCase{{"rig", "--convergence", "nan"}, "--convergence nan: not a number"},
        BadCase{{"rig", "--head", "nan,0,0.6"}, "--head nan,0,0.6: X nan is not a number"},
        BadCase{{"rig", "--head", "0,0,1e-300"}, "in front of the screen"},
        BadCase{{"rig", "--screen", "0.6,0.3,1e300"}, "--screen 0.6,0.3,1e300: D 1e300 is out of range"},
        BadCase{{"rig", "--hmd", "--fov", "nan,40,45,-45"}, "--fov nan,40,45,-45: L nan is not a number"},
        BadCase{{"rig", "--hmd", "--fov", "-90,40,45,-45"}, "each within (-90, 90) degrees"},
        BadCase{{"hid-decode", "--device", "-1", "/nonexistent.bin"},
                "--device -1: out of range; expected a whole number from 0 to 2147483647"},
        BadCase{{"can-decode", "--count", "-5"}, "--count -5: out of range; expected a whole number from 0"},
        BadCase{{"skin", "--model", "/nonexistent.glb", "--time", "nan"},
                "--time nan: not a number; expected -9200000000 to 9200000000 s"},
        BadCase{{"pick", "helicopter", "--time", "-1e10", "--ray", "0,0,5,0,0,-1"}, "--time -1e10: out of range"},
        // Devices that cannot be used: named ones are errors at the start, with the reason.
        BadCase{{"demo", "--controller", "hid:/dev/null"},
                "--controller /dev/null: a character device of the mem class (1:3), not a hidraw node"},
        BadCase{{"demo", "--tracker", "hid:/dev/doesnotexist"}, "--tracker /dev/doesnotexist: no such device"},
        BadCase{{"demo", "--controller", "hid:" + source_dir() + "/README.md"},
                "/README.md: a regular file, not a hidraw node"},
        BadCase{{"demo", "--controller", "hid:/tmp"}, "--controller /tmp: a directory, not a hidraw node"},
        BadCase{{"devices", "--controller", "hid:/dev/null"}, "not a hidraw node"},
        BadCase{{"demo", "--controller", "sim:/tmp"}, "controller script: cannot read /tmp: it is a directory"},
        BadCase{{"demo", "--controller", "sim:/dev/null"},
                "controller script: cannot read /dev/null: it is a character device"},
        BadCase{{"demo", "--hand", "sim:/tmp"}, "cannot read /tmp: it is a directory"},
        BadCase{{"demo", "--tracker", "replay:" + source_dir() + "/README.md"},
                "/README.md: not a recorded session: it is a file"},
        BadCase{{"demo", "--tracker", "nonsense"}, "unknown tracker 'nonsense'"},
        BadCase{{"devices", "--session", source_dir() + "/README.md"},
                "--session " + source_dir() + "/README.md: not a recorded session: it is a file"}),
    [](const ::testing::TestParamInfo<BadCase>& p) {
        // A readable name from the arguments: "demo_size_0x100".
        std::string name = std::to_string(p.index);
        for (const auto& a : p.param.args)
            for (char c : a) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
        return name;
    });

// The smallest and largest values each flag accepts finish, and quickly: a run's length
// follows from --frames (or --duration), never from a rate alone.
TEST(Cli, EdgeValuesFinish) {
    const std::string dir = scratch_dir("cli_edges");
    auto run = [&](std::vector<std::string> args) {
        std::vector<std::string> argv = {vergence_binary()};
        argv.insert(argv.end(), args.begin(), args.end());
        return run_process(argv, {{"DISPLAY", ""}});
    };
    for (const std::vector<std::string>& rates : {std::vector<std::string>{"--rate", "1", "--update-rate", "1"},
                                                  {"--rate", "1", "--update-rate", "12"},
                                                  {"--rate", "1000", "--update-rate", "10000"}}) {
        std::vector<std::string> args = {"demo", "--headless", "--no-render", "--frames", "3", "--out", dir + "/rates"};
        args.insert(args.end(), rates.begin(), rates.end());
        const auto r = run(args);
        EXPECT_EQ(r.exit_code, 0) << rates[1] << " " << rates[3] << ": " << r.err;
    }
    // A duration shorter than a frame records one frame: ceil(1e-300 s x 90 Hz) = 1.
    const auto rec = run({"record", "--out", dir + "/tiny", "--duration", "1e-300", "--", "demo", "--headless",
                          "--no-render", "--out", dir + "/tiny-frames"});
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    std::ifstream session(dir + "/tiny/session.json");
    const auto words = nlohmann::json::parse(session)["demo"];
    ASSERT_GE(words.size(), 2u);
    EXPECT_EQ(words[words.size() - 2], "--frames");
    EXPECT_EQ(words.back(), "1");
    // The rig at the edges of its ranges prints finite numbers.
    const auto rig = run({"rig", "--json", "--near", "0.001", "--far", "1000000", "--head", "1000,-1000,0.001",
                          "--screen", "0.01,100,0.01", "--convergence", "10000", "--ipd", "200"});
    ASSERT_EQ(rig.exit_code, 0) << rig.err;
    EXPECT_EQ(rig.out.find("null"), std::string::npos) << rig.out;  // nlohmann writes NaN and inf as null
}

// Without --update-rate, a display rate below 10 Hz runs with the default 120 Hz updates as it
// always did: the loop runs 12 a frame and drops and counts the rest. At 5 Hz, frame n opens at
// n / 5 s, when 24 n steps of 1/120 s are due: frames 1 and 2 each run 12 and drop 12. A
// session recorded so replays, to the same counts.
TEST(Cli, ALowRateWithTheDefaultUpdateRateDropsAndCountsSteps) {
    const std::string dir = scratch_dir("cli_low_rate");
    auto steps = [&](const std::string& out) {
        std::ifstream in(out + "/stats.json");
        const auto j = nlohmann::json::parse(in);
        return std::pair{j["fixed_steps"].get<int>(), j["dropped_steps"].get<int>()};
    };
    const auto demo = run_process({vergence_binary(), "demo", "--headless", "--no-render", "--frames", "3", "--rate",
                                   "5", "--out", dir + "/demo"});
    ASSERT_EQ(demo.exit_code, 0) << demo.err;
    EXPECT_EQ(steps(dir + "/demo"), (std::pair{24, 24}));
    const auto rec = run_process({vergence_binary(), "record", "--out", dir + "/session", "--", "demo", "--headless",
                                  "--no-render", "--frames", "3", "--rate", "5", "--out", dir + "/live"});
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    const auto rp =
        run_process({vergence_binary(), "replay", dir + "/session", "--max-speed", "--out", dir + "/replay"});
    ASSERT_EQ(rp.exit_code, 0) << rp.err;
    EXPECT_EQ(steps(dir + "/replay"), (std::pair{24, 24}));
}

// Devices that cannot be used, on paths that need making: a FIFO (read, it would wait for a
// writer) is no script and no hidraw node.
TEST(Cli, FifosAreNeitherScriptsNorNodes) {
    const std::string fifo = scratch_dir("cli_fifo") + "/pipe";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    for (const auto& [flag, value, says] :
         {std::tuple<std::string, std::string, std::string>{
              "--controller", "sim:" + fifo, "controller script: cannot read " + fifo + ": it is a FIFO"},
          {"--controller", "hid:" + fifo, "--controller " + fifo + ": a FIFO, not a hidraw node"},
          {"--hand", "sim:" + fifo, "it is a FIFO"}}) {
        const auto r = run_process({vergence_binary(), "demo", flag, value, "--headless", "--no-render", "--frames",
                                    "1", "--out", scratch_dir("cli_fifo_out")});
        EXPECT_EQ(r.exit_code, 2) << value;
        EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
        EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    }
}

// Every path a run writes is checked before it runs: a directory, FIFO or device where a file
// goes is one line and exit 2, never a hang (an ofstream probe of a FIFO with no reader
// waited for one: `--audio FIFO` ran into the timeout) or a failure at the end, and the run
// leaves nothing behind.
TEST(Cli, OutputPathsThatAreNotFilesFailBeforeTheRun) {
    namespace fs = std::filesystem;
    const std::string dir = scratch_dir("cli_outputs");
    const std::string fifo = dir + "/fifo", folder = dir + "/folder";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    fs::create_directories(folder);
    // Output folders with a FIFO or a folder where a frame or stats.json goes.
    fs::create_directories(dir + "/frames_fifo");
    ASSERT_EQ(mkfifo((dir + "/frames_fifo/frame_00000.png").c_str(), 0600), 0);
    fs::create_directories(dir + "/stats_folder/stats.json");
    fs::create_directories(dir + "/stats_part");
    ASSERT_EQ(mkfifo((dir + "/stats_part/stats.json.part").c_str(), 0600), 0);
    // A session folder whose earlier session has a folder where a stream goes, and one with a
    // FIFO where session.json's .part goes.
    fs::create_directories(dir + "/session/head.tum");
    std::ofstream(dir + "/session/session.json") << "{}";
    fs::create_directories(dir + "/session_part");
    std::ofstream(dir + "/session_part/session.json") << "{}";
    ASSERT_EQ(mkfifo((dir + "/session_part/session.json.part").c_str(), 0600), 0);
    const std::vector<std::string> demo = {"demo", "--headless", "--no-render", "--frames", "2"};
    auto args = [&](std::vector<std::string> before, std::vector<std::string> after) {
        before.insert(before.end(), demo.begin(), demo.end());
        before.insert(before.end(), after.begin(), after.end());
        return before;
    };
    const std::string out = dir + "/out";
    for (const auto& [a, says] : std::vector<std::pair<std::vector<std::string>, std::string>>{
             {args({}, {"--out", out, "--audio", fifo}), "--audio: " + fifo + " is a FIFO; name a file to write"},
             {args({}, {"--out", out, "--audio", folder}),
              "--audio: " + folder + " is a directory; name a file to write"},
             {args({}, {"--out", out, "--audio", "/dev/null"}),
              "--audio: /dev/null is a character device; name a file to write"},
             {args({}, {"--out", fifo}), "output folder " + fifo + " is a FIFO, not a folder; choose another --out"},
             {args({}, {"--out", dir + "/frames_fifo"}), "output folder " + dir +
                                                             "/frames_fifo: frame_00000.png is a FIFO where the run "
                                                             "writes a file; remove it or choose another --out"},
             {args({}, {"--out", dir + "/stats_folder"}), "stats.json is a directory where the run writes a file"},
             {args({}, {"--out", dir + "/stats_part"}), "stats.json.part is a FIFO where the run writes a file"},
             {args({"record", "--out", fifo, "--"}, {"--out", out}),
              "session folder " + fifo + " is a FIFO, not a folder"},
             {args({"record", "--out", dir + "/session", "--"}, {"--out", out}),
              "session folder " + dir +
                  "/session: head.tum is a directory where the run writes a file; remove it or choose another --out"},
             {args({"record", "--out", dir + "/session_part", "--"}, {"--out", out}),
              "session.json.part is a FIFO where the run writes a file"}}) {
        SCOPED_TRACE(says);
        std::vector<std::string> argv = {"timeout", "60", vergence_binary()};
        argv.insert(argv.end(), a.begin(), a.end());
        const auto r = run_process(argv);
        EXPECT_EQ(r.exit_code, 2) << r.err;
        ASSERT_EQ(lines(r.err).size(), 1u) << r.err;
        EXPECT_NE(r.err.find("vergence: error: "), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out));
    }
    EXPECT_EQ(fs::status(fifo).type(), fs::file_type::fifo);
    EXPECT_TRUE(fs::is_empty(folder));
    // The probe of a new --audio file leaves none behind when a later step fails (no OpenGL).
    const auto r =
        run_process({vergence_binary(), "demo", "--headless", "--frames", "2", "--out", out, "--audio", dir + "/a.wav"},
                    {{"LIBGL_DRIVERS_PATH", "/nonexistent"}, {"__EGL_VENDOR_LIBRARY_DIRS", "/nonexistent"}});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("OpenGL"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/a.wav"));
    EXPECT_FALSE(fs::exists(out));
}

// A device picked by kind that is not plugged in is waited for, with one notice on stderr; the
// run goes on and ends normally.
TEST(Cli, DevicesPickedByKindAreWaitedFor) {
    const auto listed = run_process({vergence_binary(), "devices", "--hid", "--usb", "--json"});
    ASSERT_EQ(listed.exit_code, 0) << listed.err;
    if (std::regex_search(listed.out, std::regex(R"("driver": "[^"])")))
        GTEST_SKIP() << "a HID or USB device with a Vergence driver is plugged in here";
    for (const auto& [flag, value, notice] : {std::tuple<const char*, const char*, const char*>{
                                                  "--controller", "hid", "vergence: waiting for a HID game controller"},
                                              {"--tracker", "hid", "vergence: waiting for a HID head tracker"},
                                              {"--controller", "usb", "vergence: waiting for a USB pad"}}) {
        const auto r = run_process({vergence_binary(), "demo", flag, value, "--headless", "--no-render", "--frames",
                                    "2", "--out", scratch_dir("cli_waiting")});
        EXPECT_EQ(r.exit_code, 0) << value << ": " << r.err;
        const auto err = lines(r.err);
        ASSERT_FALSE(err.empty());
        EXPECT_EQ(err[0].rfind(notice, 0), 0u) << err[0];
        // The rest is the run's own (the parallax budget's warning), nothing more about devices.
        EXPECT_EQ(std::count_if(err.begin(), err.end(),
                                [](const std::string& l) { return l.find("waiting") != std::string::npos; }),
                  1)
            << r.err;
        EXPECT_EQ(r.err.find("error"), std::string::npos) << r.err;
    }
}

// A hidraw node this user may not open: the error names the udev rule to install (the message
// hid-decode gives). umockdev emulates the node (a character device of class hidraw in its
// sysfs); permissions are taken away from it, and from root by dropping the capabilities that
// pass over them.
// umockdev-run preloads its library ahead of everything: an AddressSanitizer build (the asan
// preset) must not insist on coming first then. Other builds ignore the variable.
std::map<std::string, std::string> asan_under_preload() {
    const char* asan = std::getenv("ASAN_OPTIONS");
    return {{"ASAN_OPTIONS", std::string(asan && *asan ? std::string(asan) + ":" : "") + "verify_asan_link_order=0"}};
}

TEST(Cli, ANodeWithoutPermissionNamesTheUdevRule) {
    if (run_process({"sh", "-c", "command -v umockdev-run && command -v setpriv"}).exit_code != 0)
        GTEST_SKIP() << "needs umockdev-run (umockdev) and setpriv (util-linux)";
    const std::string dir = scratch_dir("cli_hidraw_permission");
    std::ofstream(dir + "/hidraw.umockdev")
        << "P: /devices/virtual/hidraw/hidraw0\nN: hidraw0\nE: DEVNAME=/dev/hidraw0\n"
           "E: MAJOR=240\nE: MINOR=0\nE: SUBSYSTEM=hidraw\nA: dev=240:0\n";
    const std::string drop = geteuid() == 0 ? "setpriv --bounding-set=-dac_override,-dac_read_search " : "";
    const auto r =
        run_process({"umockdev-run", "-d", dir + "/hidraw.umockdev", "--", "sh", "-c",
                     "chmod 000 \"$(readlink \"$UMOCKDEV_DIR/dev/hidraw0\")\" && exec " + drop + "\"$0\" \"$@\"",
                     vergence_binary(), "demo", "--controller", "hid:/dev/hidraw0", "--headless", "--no-render",
                     "--frames", "1", "--out", dir + "/out"},
                    asan_under_preload());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    ASSERT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("--controller /dev/hidraw0: permission denied; install the udev rule"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("sudo cp udev/70-vergence.rules /etc/udev/rules.d/"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}

TEST(Cli, HelpAndVersionExitZero) {
    const auto h = run_process({vergence_binary(), "--help"});
    EXPECT_EQ(h.exit_code, 0);
    EXPECT_NE(h.out.find("demo"), std::string::npos);
    EXPECT_NE(h.out.find("rig"), std::string::npos);
    const auto v = run_process({vergence_binary(), "--version"});
    EXPECT_EQ(v.exit_code, 0);
    EXPECT_EQ(v.out.rfind("vergence ", 0), 0u);
    const auto l = run_process({vergence_binary(), "demo", "--list"});
    EXPECT_EQ(l.exit_code, 0);
    EXPECT_NE(l.out.find("helicopter"), std::string::npos);
    EXPECT_NE(l.out.find("landscape"), std::string::npos);
}

TEST(Cli, FailedRunsLeaveNoOutputFolder) {
    const std::string base = scratch_dir("cli_leftovers");
    // Bad input found before the folder is made.
    const std::string a = base + "/bad-mode";
    EXPECT_EQ(run_process({vergence_binary(), "demo", "--stereo", "nope", "--out", a}).exit_code, 2);
    EXPECT_FALSE(std::filesystem::exists(a));
    // No OpenGL driver: the folder made for the run is removed again.
    const std::string b = base + "/no-gl";
    const auto r = run_process({vergence_binary(), "demo", "--headless", "--frames", "2", "--out", b},
                               {{"LIBGL_DRIVERS_PATH", "/nonexistent"}, {"__EGL_VENDOR_LIBRARY_DIRS", "/nonexistent"}});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("OpenGL"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(b));
}

}  // namespace
}  // namespace vergence::test
