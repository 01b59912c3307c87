// What a frame waits for: each frame's latch_to_display_ms is the time from the head pose's
// latch to the frame's predicted display time. On the virtual clock the latch is at the slot's
// opening, one display period (the slot grid's step) before its display; --late-latch reads
// the devices again just before the draw, which on the virtual clock brings nothing new: the
// same pixels. On the steady clock (the simulated display period: the loop sleeps to each
// slot) no latch comes before its slot opened.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

json run(const std::string& name, std::vector<std::string> args) {
    const std::string dir = scratch_dir(name);
    std::vector<std::string> argv = {vergence_binary(), "demo",  "helicopter", "--headless", "--no-frames",
                                     "--size",          "96x54", "--out",      dir};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir + "/stats.json");
    return json::parse(in);
}

TEST(Latch, OnTheVirtualClockTheLatchIsOneSlotBeforeTheDisplay) {
    for (const bool late : {false, true}) {
        std::vector<std::string> args = {"--frames", "12", "--rate", "90", "--tracker", "sim:orbit"};
        if (late) args.push_back("--late-latch");
        const json s = run(late ? "latch_virtual_late" : "latch_virtual", args);
        std::int64_t previous = 0;  // the run's start: slot 0
        for (const json& f : s["per_frame"]) {
            const std::int64_t display = f["display_time_ns"];
            EXPECT_NEAR(f["latch_to_display_ms"].get<double>(), (display - previous) / 1e6, 1e-9) << f["index"];
            previous = display;
        }
    }
    const json early = run("latch_virtual_hashes", {"--frames", "12", "--tracker", "sim:orbit"});
    const json late = run("latch_virtual_hashes_late", {"--frames", "12", "--tracker", "sim:orbit", "--late-latch"});
    EXPECT_EQ(early["frame_hashes"], late["frame_hashes"]);
}

// On the steady clock a frame starts when its slot opens, one period before its display, and
// latches after that: never more than a period before the display (how much less depends on
// the machine's load, which a test does not judge).
TEST(Latch, OnTheSteadyClockNoLatchIsBeforeItsSlotOpened) {
    for (const bool late : {false, true}) {
        std::vector<std::string> args = {"--frames", "20", "--rate", "60", "--clock", "steady"};
        if (late) args.push_back("--late-latch");
        const json s = run(late ? "latch_steady_late" : "latch_steady", args);
        for (const json& f : s["per_frame"])
            EXPECT_LE(f["latch_to_display_ms"].get<double>(), 1000.0 / 60 + 1e-6) << f["index"];
    }
}

TEST(Latch, LateLatchIsRefusedWhereItCannotBe) {
    const auto cluster = run_process({vergence_binary(), "demo", "helicopter", "--late-latch", "--cluster", "--display",
                                      source_dir() + "/examples/displays/desktop.json"});
    EXPECT_EQ(cluster.exit_code, 2);
    EXPECT_NE(cluster.err.find("--late-latch does not go with --cluster"), std::string::npos) << cluster.err;
    const auto xr = run_process({vergence_binary(), "demo", "helicopter", "--late-latch", "--xr"});
    EXPECT_EQ(xr.exit_code, 2);
    EXPECT_NE(xr.err.find("--late-latch does not go with --xr"), std::string::npos) << xr.err;
}

}  // namespace
}  // namespace vergence::test
