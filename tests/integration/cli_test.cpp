// Every bad argument exits 2 with one line on stderr, and leaves nothing behind.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <ostream>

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
        BadCase{{}, "a command is needed"},
        BadCase{{"frobnicate"}, "frobnicate"},
        BadCase{{"demo", "nosuch"}, "unknown scene 'nosuch'"},
        BadCase{{"demo", "--stereo", "sbs"}, "unknown output mode 'sbs'; choose one of: side-by-side"},
        BadCase{{"demo", "--size", "640"}, "expected WIDTHxHEIGHT"},
        BadCase{{"demo", "--size", "640x"}, "expected WIDTHxHEIGHT"},
        BadCase{{"demo", "--size", "0x100"}, "between 16 and 8192"},
        BadCase{{"demo", "--size", "axb"}, "expected WIDTHxHEIGHT"},
        BadCase{{"demo", "--screen", "0.6,0.3"}, "expected 3 comma-separated numbers"},
        BadCase{{"demo", "--screen", "0.6,-0.3,0.6"}, "must be positive"},
        BadCase{{"demo", "--ipd", "-3"}, "--ipd"},
        BadCase{{"demo", "--ipd", "wide"}, "--ipd"},
        BadCase{{"demo", "--convergence", "0"}, "--convergence"},
        BadCase{{"demo", "--tracker", "sim:nope"}, "unknown tracker 'sim:nope'"},
        BadCase{{"demo", "--rate", "0"}, "--rate"},
        BadCase{{"demo", "--frames", "-2"}, "--frames"},
        BadCase{{"demo", "--headless", "--window"}, "excludes"},
        BadCase{{"demo", "--headless", "--stereo", "quad-buffer"}, "use one of: side-by-side"},
        BadCase{{"demo", "--window"}, "no display"},
        BadCase{{"demo", "--clock", "sundial"}, "--clock"},
        BadCase{{"hid-decode"}, "source is required"},
        BadCase{{"hid-decode", "/nonexistent.bin"}, "/nonexistent.bin"},
        BadCase{{"demo", "--controller", "usb:1"}, "expected sim:SCRIPT"},
        BadCase{{"demo", "--bogus"}, "--bogus"},
        BadCase{{"demo", "--out", "/proc/vergence-cannot-be-here"}, "output folder"},
        BadCase{{"rig", "--fov", "-40,40,40,-40"}, "--hmd"},
        BadCase{{"rig", "--hmd", "--fov", "50,40,45,-45"}, "left < right"},
        BadCase{{"rig", "--hmd", "--fov", "-50,40,45"}, "expected 4 comma-separated numbers"},
        BadCase{{"rig", "--near", "0.5", "--far", "0.1"}, "--far must be greater"},
        BadCase{{"rig", "--head", "0,0,-1"}, "in front of the screen"},
        BadCase{{"rig", "--hmd", "--screen", "1,1,1"}, "excludes"},
        BadCase{{"demo", "--controller", "joystick"}, "expected sim:SCRIPT"},
        BadCase{{"demo", "--controller", "sim:/nonexistent/pad.txt"}, "cannot read controller script"},
        BadCase{{"demo", "--tracker", "replay:/nonexistent"}, "not a recorded session"},
        BadCase{{"record", "--", "demo"}, "--out"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--", "rig"}, "expected a demo command"},
        BadCase{{"record", "--out", "/tmp/vergence-cli-never", "--duration", "-1", "--", "demo"}, "--duration"},
        BadCase{{"record", "--out", "/proc/vergence-no", "--", "demo"}, "session folder"},
        BadCase{{"replay", "/nonexistent"}, "not a recorded session"},
        BadCase{{"replay"}, "session"},
        BadCase{{"devices", "--controller", "sim:/nonexistent"}, "cannot read controller script"}),
    [](const ::testing::TestParamInfo<BadCase>& p) {
        // A readable name from the arguments: "demo_size_0x100".
        std::string name = std::to_string(p.index);
        for (const auto& a : p.param.args)
            for (char c : a) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
        return name;
    });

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
