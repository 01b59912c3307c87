// The display file (application/display_file.h): the examples load, the rig made from the
// CAVE gives each wall the eyes of Kooima's generalized perspective projection (computed
// here from the corners, "Generalized Perspective Projection", 2008), and every check on load
// is one line naming the file and the screen.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include <glm/geometric.hpp>

#include "application/display_file.h"
#include "application/net_devices.h"
#include "application/run_options.h"
#include "tests/support/process.h"

namespace vergence::application {
namespace {

std::string example(const std::string& name) { return test::source_dir() + "/examples/displays/" + name; }

TEST(DisplayFile, EveryExampleLoads) {
    for (const char* name : {"desktop.json", "cave.json", "powerwall.json"}) {
        auto d = load_display_file(example(name));
        ASSERT_TRUE(d) << d.error().message;
        EXPECT_NO_THROW(display_rig(*d)) << name;
    }
    auto desk = load_display_file(example("desktop.json"));
    ASSERT_TRUE(desk);
    ASSERT_EQ(desk->screens.size(), 1u);
    EXPECT_EQ(desk->screens[0].corners.width_m(), 0.6);
    EXPECT_EQ(desk->screens[0].corners.height_m(), 0.3375);
    EXPECT_EQ(*desk->head, glm::dvec3(0, 0, 0.65));

    auto wall = load_display_file(example("powerwall.json"));
    ASSERT_TRUE(wall);
    ASSERT_EQ(wall->screens.size(), 4u);
    for (const DisplayScreen& s : wall->screens) {
        EXPECT_NEAR(s.corners.width_m(), 1.2, 1e-12) << s.name;
        EXPECT_NEAR(s.corners.height_m(), 0.675, 1e-12) << s.name;
        EXPECT_EQ(s.size, (stereo::Extent{1920, 1080}));
    }
    // Two 20 mm bezels between neighbouring panels' images.
    EXPECT_NEAR(wall->screens[1].corners.lower_left.x - wall->screens[0].corners.lower_right.x, 0.04, 1e-12);
    EXPECT_NEAR(wall->screens[2].corners.lower_left.y - wall->screens[0].corners.upper_left.y, 0.04, 1e-12);
}

TEST(DisplayFile, CaveIsAThreeMetreCubeSeenFromItsMiddle) {
    auto d = load_display_file(example("cave.json"));
    ASSERT_TRUE(d) << d.error().message;
    ASSERT_EQ(d->screens.size(), 4u);
    EXPECT_EQ(d->nodes, 4);
    EXPECT_EQ(*d->head, glm::dvec3(0, 1.7, 0));
    EXPECT_EQ(d->ipd_mm, 63.0);
    const char* names[] = {"front", "left", "right", "floor"};
    // Each wall's inward normal: the viewer's side.
    const glm::dvec3 normals[] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}};
    for (int i = 0; i < 4; ++i) {
        const DisplayScreen& s = d->screens[i];
        EXPECT_EQ(s.name, names[i]);
        EXPECT_EQ(s.node, i);
        EXPECT_EQ(s.size, (stereo::Extent{1920, 1920}));
        EXPECT_EQ(s.mode, stereo::OutputMode::side_by_side);
        EXPECT_EQ(s.corners.width_m(), 3.0) << s.name;
        EXPECT_EQ(s.corners.height_m(), 3.0) << s.name;
        EXPECT_NEAR(glm::distance(s.corners.normal(), normals[i]), 0, 1e-15) << s.name;
        EXPECT_NEAR(s.corners.distance(*d->head), i == 3 ? 1.7 : 1.5, 1e-15) << s.name;
    }
    EXPECT_EQ(d->screens[0].corners.lower_left, glm::dvec3(-1.5, 0, -1.5));
    EXPECT_EQ(d->screens[0].corners.upper_left, glm::dvec3(-1.5, 3, -1.5));
    // The tracker's z-up room turned y-up: its +z (up) is tracking +y, its +y is -z (the front).
    const glm::dquat q = d->tracker_transform.rotation;
    EXPECT_NEAR(glm::distance(q * glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0)), 0, 1e-12);
    EXPECT_NEAR(glm::distance(q * glm::dvec3(0, 1, 0), glm::dvec3(0, 0, -1)), 0, 1e-12);
}

// Kooima (2008): the screen's basis, the frustum on the near plane, glFrustum, and the view
// as the basis rotation after a translation by -pe. Column-major, as glm stores it.
struct Kooima {
    glm::dmat4 projection, view;
};
Kooima kooima(const glm::dvec3& pa, const glm::dvec3& pb, const glm::dvec3& pc, const glm::dvec3& pe, double n,
              double f) {
    const glm::dvec3 vr = glm::normalize(pb - pa), vu = glm::normalize(pc - pa);
    const glm::dvec3 vn = glm::normalize(glm::cross(vr, vu));
    const glm::dvec3 va = pa - pe, vb = pb - pe, vc = pc - pe;
    const double d = -glm::dot(vn, va);
    const double l = glm::dot(vr, va) * n / d, r = glm::dot(vr, vb) * n / d;
    const double b = glm::dot(vu, va) * n / d, t = glm::dot(vu, vc) * n / d;
    Kooima k{glm::dmat4(0.0), glm::dmat4(0.0)};
    k.projection[0][0] = 2 * n / (r - l);
    k.projection[1][1] = 2 * n / (t - b);
    k.projection[2][0] = (r + l) / (r - l);
    k.projection[2][1] = (t + b) / (t - b);
    k.projection[2][2] = -(f + n) / (f - n);
    k.projection[2][3] = -1;
    k.projection[3][2] = -2 * f * n / (f - n);
    const glm::dvec3 rows[3] = {vr, vu, vn};
    for (int row = 0; row < 3; ++row) {
        for (int c = 0; c < 3; ++c) k.view[c][row] = rows[row][c];
        k.view[3][row] = -glm::dot(rows[row], pe);
    }
    k.view[3][3] = 1;
    return k;
}

// Every screen of every example (the desktop monitor, the CAVE's walls, the powerwall's tiles)
// from the file's head: the rig's eyes are Kooima's, computed here from the corners.
TEST(DisplayFile, EveryExampleScreensEyesAreKooimasFromTheFilesHead) {
    for (const char* file : {"desktop.json", "cave.json", "powerwall.json"}) {
        auto d = load_display_file(example(file));
        ASSERT_TRUE(d) << d.error().message;
        const stereo::StereoRig rig = display_rig(*d);
        ASSERT_EQ(rig.screen_count(), d->screens.size());
        ASSERT_TRUE(d->head) << file;
        const glm::dvec3 head = *d->head;
        // Eyes 63 mm apart along the head's x axis (identity orientation).
        const glm::dvec3 eyes_at[2] = {head - glm::dvec3(0.0315, 0, 0), head + glm::dvec3(0.0315, 0, 0)};
        for (std::size_t i = 0; i < d->screens.size(); ++i) {
            const stereo::Screen& s = d->screens[i].corners;
            const stereo::EyeViews eyes = rig.eyes(head, glm::dquat(1, 0, 0, 0), i);
            const stereo::Eye* got[2] = {&eyes.left, &eyes.right};
            for (int e = 0; e < 2; ++e) {
                const Kooima k =
                    kooima(s.lower_left, s.lower_right, s.upper_left, eyes_at[e], rig.near_clip(), rig.far_clip());
                EXPECT_NEAR(glm::distance(got[e]->position, eyes_at[e]), 0, 1e-15);
                EXPECT_TRUE(got[e]->valid);
                for (int c = 0; c < 4; ++c)
                    for (int r = 0; r < 4; ++r) {
                        EXPECT_NEAR(got[e]->projection[c][r], k.projection[c][r], 1e-12)
                            << file << " " << d->screens[i].name << " eye " << e << " projection [" << c << "][" << r
                            << "]";
                        EXPECT_NEAR(got[e]->view[c][r], k.view[c][r], 1e-12)
                            << file << " " << d->screens[i].name << " eye " << e << " view [" << c << "][" << r << "]";
                    }
            }
        }
    }
}

TEST(DisplayFile, TheCaveFrontWallByHand) {
    auto d = load_display_file(example("cave.json"));
    ASSERT_TRUE(d) << d.error().message;
    const stereo::StereoRig rig = display_rig(*d);
    const glm::dvec3 head = *d->head;
    // One number by hand: the front wall from the left eye, 1.5 m away, near 0.05 m: the
    // window's left edge is (-1.5 + 0.0315) 0.05 / 1.5.
    const stereo::EyeViews front = rig.eyes(head, glm::dquat(1, 0, 0, 0), 0);
    EXPECT_NEAR(front.left.frustum.left, -1.4685 * 0.05 / 1.5, 1e-15);
    EXPECT_NEAR(front.left.frustum.top, 1.3 * 0.05 / 1.5, 1e-15);
}

// ---- the checks on load ----

// ctest runs each test as a process of its own, two at a time: the folder names the test.
std::string write_file(const std::string& text) {
    static int count = 0;
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    const std::string path = test::scratch_dir("display_" + name + "_" + std::to_string(count++)) + "/room.json";
    std::ofstream(path) << text;
    return path;
}

// One screen "a", 1 m x 0.5 m at z = 0, with `extra` keys added to it.
std::string screen(const std::string& name = "a", const std::string& extra = "", double z = 0) {
    const std::string zs = std::to_string(z);
    return R"({"name": ")" + name + R"(", "lower_left": [-0.5, 0, )" + zs + R"(], "lower_right": [0.5, 0, )" + zs +
           R"(], "upper_left": [-0.5, 0.5, )" + zs + R"(], "size": [1920, 1080])" + extra + "}";
}

std::string room(const std::string& screens, const std::string& extra = "") {
    return R"({"screens": [)" + screens + "]" + extra + "}";
}

// The error a file gives: one line, naming the file.
std::string error_of(const std::string& text) {
    const std::string path = write_file(text);
    auto d = load_display_file(path);
    if (d) return "(loaded)";
    const std::string& m = d.error().message;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(m.rfind("--display ", 0), 0u) << m;
    EXPECT_NE(m.find(path), std::string::npos) << m;
    return m.substr(m.find(path) + path.size());
}

TEST(DisplayFile, DefaultsAndOptionalKeys) {
    auto d = load_display_file(write_file(room(screen())));
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_EQ(d->ipd_mm, 63.0);
    EXPECT_FALSE(d->head);
    EXPECT_EQ(d->rectangle_tolerance_m, 1e-3);
    EXPECT_EQ(d->nodes, 1);
    EXPECT_EQ(d->screens[0].node, 0);
    EXPECT_EQ(d->screens[0].mode, stereo::OutputMode::anaglyph);
    EXPECT_FALSE(d->screens[0].position);
    EXPECT_FALSE(d->screens[0].monitor);
    EXPECT_FALSE(d->screens[0].fullscreen);
    EXPECT_EQ(d->tracker_transform.translation, glm::dvec3(0.0));

    auto full = load_display_file(
        write_file(room(screen("a", R"(, "monitor": 2, "fullscreen": true, "mode": "quad-buffer")") + "," +
                            screen("b", R"(, "position": [-1920, 40], "node": 1)"),
                        R"(, "ipd_mm": 58.5, "head": [0, 0.25, 2], "rectangle_tolerance_m": 0.002,)"
                        R"( "tracker_transform": {"position": [1, 2, 3], "orientation": [0, 0, 0, 1]})")));
    ASSERT_TRUE(full) << full.error().message;
    EXPECT_EQ(full->screens[0].monitor, 2);
    EXPECT_TRUE(full->screens[0].fullscreen);
    EXPECT_EQ(full->screens[0].mode, stereo::OutputMode::quad_buffer);
    EXPECT_EQ(full->screens[1].position, (std::array<int, 2>{-1920, 40}));
    EXPECT_EQ(full->nodes, 2);
    EXPECT_EQ(full->ipd_mm, 58.5);
    EXPECT_EQ(display_rig(*full).ipd(), 0.0585);
    EXPECT_EQ(full->tracker_transform.translation, glm::dvec3(1, 2, 3));
}

TEST(DisplayFile, RectangleWithinTheTolerance) {
    // upper_left 0.5 mm along the bottom edge: within the default 1 mm; 5 mm is not, unless the
    // file allows 10 mm.
    auto tilted = [](double dx, const std::string& extra) {
        return room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [)" +
                        std::to_string(dx) + R"(, 1, 0], "size": [100, 100]})",
                    extra);
    };
    EXPECT_EQ(error_of(tilted(0.0005, "")), "(loaded)");
    EXPECT_EQ(error_of(tilted(0.005, "")),
              ": screen \"a\": lower_left, lower_right and upper_left are not a rectangle's corners: its edges meet at "
              "89.7135 degrees, upper_left 0.005 m off the perpendicular (rectangle_tolerance_m 0.001)");
    EXPECT_EQ(error_of(tilted(0.005, R"(, "rectangle_tolerance_m": 0.01)")), "(loaded)");
    // However loose the tolerance, edges that meet more than 2 degrees off square are refused.
    EXPECT_NE(error_of(tilted(0.05, R"(, "rectangle_tolerance_m": 0.1)")).find("meet at 87.1376 degrees"),
              std::string::npos);
}

TEST(DisplayFile, EachCheckIsOneLineNamingTheFileAndTheScreen) {
    const std::string a = screen("a");
    const struct {
        std::string text, error;
    } cases[] = {
        {"{\"screens\": [", ": not JSON: "},
        {room(R"({"name": "a", "lower_left": [NaN, 0, 0]})"), ": not JSON: "},
        {room(R"({"name": "a", "lower_left": [1e400, 0, 0]})"),
         ": not JSON: [json.exception.out_of_range.406] number overflow parsing '1e400'"},
        {room(a, R"(, "colour": "red")"),
         ": unknown key \"colour\" (expected screens, tracker_transform, ipd_mm, head, rectangle_tolerance_m)"},
        {room(screen("a", R"(, "bezel_mm": 20)")),
         ": screen \"a\": unknown key \"bezel_mm\" (expected name, lower_left, lower_right, upper_left, size, "
         "position, monitor, fullscreen, mode, node)"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "size": [100, 100]})"),
         ": screen \"a\": needs \"upper_left\" (lower_left, lower_right, upper_left: its corners [x, y, z] in "
         "metres, as the viewer sees them)"},
        {room(R"({"name": "a", "lower_left": [1e300, 0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 1, 0]})"),
         ": screen \"a\": lower_left: 1e+300 is out of range; expected -1000 to 1000 m"},
        {room(R"({"name": "a", "lower_left": [0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 1, 0]})"),
         ": screen \"a\": lower_left: expected [x, y, z] in metres"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [0, 0, 0], "upper_left": [0, 1, 0]})"),
         ": screen \"a\": degenerate: lower_left to lower_right is 0 m; a side is at least 0.001 m"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 0, 0]})"),
         ": screen \"a\": degenerate: lower_left to upper_left is 0 m; a side is at least 0.001 m"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [1, 1, 0]})"),
         ": screen \"a\": lower_left, lower_right and upper_left are not a rectangle's corners: its edges meet at "
         "45 degrees, upper_left 1 m off the perpendicular (rectangle_tolerance_m 0.001)"},
        {room(screen("a", R"(, "mode": "stereo3d")")),
         ": screen \"a\": unknown output mode 'stereo3d'; choose one of: " + stereo::output_mode_list()},
        {room(screen("a", R"(, "mode": 3)")),
         ": screen \"a\": mode: expected an output mode: " + stereo::output_mode_list()},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 1, 0],)"
              R"( "size": [8, 1080]})"),
         ": screen \"a\": size: 8 is out of range; expected 16 to 8192 pixels"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 1, 0],)"
              R"( "size": [1920, 1e6]})"),
         ": screen \"a\": size: expected a whole number from 16 to 8192 pixels"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 1, 0],)"
              R"( "size": [99999999999999999999, 1080]})"),
         ": screen \"a\": size: expected a whole number from 16 to 8192 pixels"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 1, 0],)"
              R"( "size": [18446744073709551615, 1080]})"),
         ": screen \"a\": size: 18446744073709551615 is out of range; expected 16 to 8192 pixels"},
        {room(R"({"name": "a", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0], "upper_left": [0, 1, 0]})"),
         ": screen \"a\": needs \"size\" ([width, height] in pixels)"},
        {room(a + "," + screen("b") + "," + screen("a")),
         ": screens[2]: the name \"a\" is screens[0]'s too; each screen's name is its own"},
        {room(screen("a b")),
         ": screens[0]: name \"a b\": expected one word of letters, digits, '-' and '_', at most "
         "64 (it names the screen's output folder)"},
        {room(screen("..")),
         ": screens[0]: name \"..\": expected one word of letters, digits, '-' and '_', at most "
         "64 (it names the screen's output folder)"},
        {room(R"({"lower_left": [0, 0, 0]})"), ": screens[0]: needs \"name\""},
        {room(a + "," + screen("b", R"(, "node": 2)")),
         ": node 1 drives no screen: nodes are MPI ranks 0 to 2 and each drives at least one screen"},
        {room(screen("a", R"(, "node": 64)")), ": screen \"a\": node: 64 is out of range; expected 0 to 63"},
        {room(screen("a", R"(, "node": -1)")), ": screen \"a\": node: -1 is out of range; expected 0 to 63"},
        {room(screen("a", R"(, "position": [0, 0], "monitor": 1)")),
         ": screen \"a\": give \"position\" (a window's place) or \"monitor\" (the monitor it opens on), not both"},
        {room(screen("a", R"(, "position": [0, 0], "fullscreen": true)")),
         ": screen \"a\": \"fullscreen\" fills a monitor: give \"monitor\", not \"position\""},
        {room(screen("a", R"(, "fullscreen": 1)")), ": screen \"a\": fullscreen: expected true or false"},
        {room(screen("a", R"(, "position": [0.5, 0])")),
         ": screen \"a\": position: expected a whole number from -65536 to 65536 pixels"},
        {room(a, R"(, "head": [0, 0.25, -1])"),
         ": screen \"a\": the head [0, 0.25, -1] is not in front of it (-1 m from its plane; at least 0.001 m): "
         "are lower_left, lower_right and upper_left as the viewer sees them?"},
        {room(a, R"(, "ipd_mm": 300)"), ": ipd_mm: 300 is out of range; expected 0 to 200 mm"},
        {room(a, R"(, "rectangle_tolerance_m": 1)"), ": rectangle_tolerance_m: 1 is out of range; expected 0 to 0.1 m"},
        {room(a, R"(, "tracker_transform": {"orientation": [0, 0, 0, 0.5]})"),
         ": tracker_transform: orientation: must be a unit quaternion (its length is 0.500000)"},
        {room(a, R"(, "tracker_transform": {"translation": [0, 0, 0]})"),
         ": tracker_transform: unknown key \"translation\" (expected position, orientation)"},
        {room(a, R"(, "tracker_transform": [0, 0, 0, 0, 0, 0, 1])"),
         ": tracker_transform: expected {\"position\": [x, y, z], \"orientation\": [x, y, z, w]}"},
        {room(""), ": screens: needs at least one screen"},
        {R"({"head": [0, 0, 1]})", ": needs \"screens\", the list of the room's screens"},
        {"[]", ": expected an object with \"screens\""},
        {room("3"), ": screens[0]: expected an object with name, lower_left, lower_right, upper_left, size"},
    };
    for (const auto& c : cases) EXPECT_EQ(error_of(c.text).substr(0, c.error.size()), c.error) << c.text;

    std::string many;
    for (int i = 0; i < 65; ++i) many += (i ? "," : "") + screen("s" + std::to_string(i));
    EXPECT_EQ(error_of(room(many)), ": screens: 65 screens; at most 64");
    many = many.substr(0, many.rfind(",{"));
    EXPECT_EQ(error_of(room(many)), "(loaded)");
}

TEST(DisplayFile, TooDeepOrNotAFile) {
    // The schema nests four deep; a file twenty deep is refused before it is parsed.
    const std::string deep = write_file(R"({"screens": )" + std::string(20, '[') + std::string(20, ']') + "}");
    auto d = load_display_file(deep);
    ASSERT_FALSE(d);
    EXPECT_EQ(d.error().message, "--display: " + deep + ":1:28: JSON nested deeper than 16 levels");

    const std::string dir = test::scratch_dir("display_dir");
    auto is_dir = load_display_file(dir);
    ASSERT_FALSE(is_dir);
    EXPECT_EQ(is_dir.error().message, "--display: cannot read " + dir + ": it is a directory, not a regular file");

    auto gone = load_display_file(dir + "/gone.json");
    ASSERT_FALSE(gone);
    EXPECT_EQ(gone.error().message, "--display: cannot read " + dir + "/gone.json: No such file or directory");

    const std::string fifo = dir + "/fifo.json";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    auto is_fifo = load_display_file(fifo);
    ASSERT_FALSE(is_fifo);
    EXPECT_EQ(is_fifo.error().message, "--display: cannot read " + fifo + ": it is a FIFO, not a regular file");
}

TEST(DisplayFile, UnreadableFile) {
    if (::geteuid() == 0) GTEST_SKIP() << "root reads files whatever their mode";
    const std::string locked = write_file(room(screen()));
    ASSERT_EQ(::chmod(locked.c_str(), 0), 0);
    auto unreadable = load_display_file(locked);
    ASSERT_FALSE(unreadable);
    EXPECT_EQ(unreadable.error().message, "--display: cannot read " + locked + ": Permission denied");
}

// What a run takes from the file where no flag says otherwise: the IPD, the tracker transform
// (for network trackers), a still head at the file's head; the first screen's mode and size
// for what names one. A typed flag wins.
TEST(DisplayFile, TheRunTakesTheFilesIpdTrackerTransformAndHead) {
    auto o = parse_run_words({"--display", example("cave.json")}, "demo", {});
    ASSERT_TRUE(o) << o.error().message;
    ASSERT_TRUE(o->room);
    EXPECT_EQ(o->room->screens.size(), 4u);
    EXPECT_EQ(o->ipd_mm, 63.0);
    EXPECT_EQ(o->tracker, "sim:still");
    EXPECT_EQ(o->mode, stereo::OutputMode::side_by_side);
    EXPECT_EQ(o->size.width, 1920);
    // cave.json's tracker room is z-up: -90 degrees about x takes it onto the CAVE's y-up.
    auto t = parse_tracker_transform(o->tracker_transform);
    ASSERT_TRUE(t) << o->tracker_transform;
    EXPECT_NEAR(t->rotation.x, -std::sqrt(0.5), 1e-15);
    EXPECT_NEAR(t->rotation.w, std::sqrt(0.5), 1e-15);
    EXPECT_NEAR(glm::length(t->translation), 0.0, 1e-15);

    auto typed = parse_run_words({"--display", example("cave.json"), "--ipd", "70", "--tracker", "sim:orbit",
                                  "--tracker-transform", "1,2,3,0,0,0,1"},
                                 "demo", {});
    ASSERT_TRUE(typed) << typed.error().message;
    EXPECT_EQ(typed->ipd_mm, 70.0);
    EXPECT_EQ(typed->tracker, "sim:orbit");
    EXPECT_EQ(typed->tracker_transform, "1,2,3,0,0,0,1");
}

}  // namespace
}  // namespace vergence::application
