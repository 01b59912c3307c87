// What the network devices make of their flags (application/net_devices.h): the tracker
// transform's numbers, a controller map read and checked, and where a map puts each input on
// the network gamepad, against the generic pad's numbered table (devices/gamepad.h: a is
// button 1, b button 4, the triggers buttons 7 and 8, leftx X, lefty Y, rightx Rz, righty Z).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "application/net_devices.h"
#include "tests/support/process.h"

namespace vergence::application {
namespace {

TEST(TrackerTransform, SevenNumbersAUnitQuaternionAndClearErrors) {
    auto t = parse_tracker_transform("0.5,-1.2,3,0,0.70710678118654757,0,0.70710678118654757");
    ASSERT_TRUE(t) << t.error().message;
    EXPECT_EQ(t->translation, glm::dvec3(0.5, -1.2, 3));
    // 90 degrees about y takes +x to -z.
    const glm::dvec3 x = t->rotation * glm::dvec3(1, 0, 0);
    EXPECT_NEAR(x.x, 0, 1e-12);
    EXPECT_NEAR(x.z, -1, 1e-12);
    for (const char* bad : {"1,2,3", "0,0,0,0,0,0,2", "0,0,0,0,0,0,nan", "0,0,0,0,0,0,0", "a,0,0,0,0,0,1"}) {
        auto r = parse_tracker_transform(bad);
        ASSERT_FALSE(r) << bad;
        EXPECT_NE(r.error().message.find("--tracker-transform"), std::string::npos) << r.error().message;
    }
}

std::string map_file(const std::string& name, const std::string& text) {
    const std::string path = test::scratch_dir(name) + "/map.json";
    std::ofstream(path) << text;
    return path;
}

TEST(ControllerMap, MappedInputsGoWhereTheNumberedTableReadsThemAndTheRestTakeWhatIsFree) {
    auto m = load_controller_map(map_file(
        "map_ok", R"({"buttons": {"0": "righttrigger", "1": "a", "5": "b"}, "axes": {"0": "rightx", "1": "righty"}})"));
    ASSERT_TRUE(m) << m.error().message;
    auto p = place_controls(*m, 8, 4);
    ASSERT_TRUE(p) << p.error().message;
    EXPECT_EQ(p->buttons.at(0), 8);  // righttrigger
    EXPECT_EQ(p->buttons.at(1), 1);  // a
    EXPECT_EQ(p->buttons.at(5), 4);  // b
    // The unmapped buttons 2, 3, 4, 6, 7 take buttons 2, 3, 5, 6, 7 (1, 4 and 8 are taken).
    EXPECT_EQ(p->buttons.at(2), 2);
    EXPECT_EQ(p->buttons.at(3), 3);
    EXPECT_EQ(p->buttons.at(4), 5);
    EXPECT_EQ(p->buttons.at(6), 6);
    EXPECT_EQ(p->buttons.at(7), 7);
    // rightx is Rz (slot 5), righty Z (slot 2); channels 2 and 3 take X and Y (slots 0, 1).
    EXPECT_EQ(p->axes.at(0), 5);
    EXPECT_EQ(p->axes.at(1), 2);
    EXPECT_EQ(p->axes.at(2), 0);
    EXPECT_EQ(p->axes.at(3), 1);
}

TEST(ControllerMap, WithoutAMapInputsAreNumbered) {
    auto p = place_controls({}, 32, 8);
    ASSERT_TRUE(p);
    for (int i = 0; i < 32; ++i) EXPECT_EQ(p->buttons.at(i), i + 1);
    for (int j = 0; j < 8; ++j) EXPECT_EQ(p->axes.at(j), j);
}

TEST(ControllerMap, BadMapsSayWhatIsWrong) {
    const std::pair<const char*, const char*> cases[] = {
        {R"([1, 2])", "expected an object"},
        {R"({"buttons": {"0": "fire"}})", "\"fire\" is not a gamepad button"},
        {R"({"axes": {"0": "a"}})", "\"a\" is not a gamepad axis"},
        {R"({"buttons": {"-1": "a"}})", "expected the device's number"},
        {R"({"knobs": {}})", "unknown key \"knobs\""},
        {R"({"buttons": {"0": 3}})", "expected a control's name"},
        {R"({"buttons": )", "not JSON"},
    };
    for (const auto& [text, said] : cases) {
        auto m = load_controller_map(map_file("map_bad", text));
        ASSERT_FALSE(m) << text;
        EXPECT_NE(m.error().message.find(said), std::string::npos) << m.error().message;
    }
    // Valid names the pad cannot place: the dpad (no hat), a trigger as an axis, one control twice.
    ControllerMap dpad;
    dpad.buttons[0] = "dpup";
    EXPECT_FALSE(place_controls(dpad, 4, 0));
    ControllerMap trigger;
    trigger.axes[0] = "righttrigger";
    EXPECT_FALSE(place_controls(trigger, 0, 2));
    ControllerMap twice;
    twice.buttons[0] = twice.buttons[1] = "a";
    EXPECT_FALSE(place_controls(twice, 2, 0));
    EXPECT_FALSE(load_controller_map(test::scratch_dir("map_none") + "/missing.json"));
}

}  // namespace
}  // namespace vergence::application
