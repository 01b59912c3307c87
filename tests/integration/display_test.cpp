// Multi-screen displays (`--display FILE.json`) on one machine: every screen drawn from the
// one head into its own folder with its own stats.json; a screen drawn in a room is the same
// screen drawn alone; and the seam: a straight line behind the corner of a CAVE continues from
// the front wall's image onto the left wall's, where the geometry of the walls and the eye
// says it must.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "application/application.h"
#include "runtime/render/image.h"
#include "runtime/scene/shapes.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

json read_json(const std::string& path) {
    std::ifstream in(path);
    return json::parse(in);
}

std::string write_file(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
    return path;
}

// The CAVE's front and left walls as examples/displays/cave.json has them (a 3 m cube, the
// floor's centre at the tracking origin, y up), small images.
std::string two_walls(const std::string& dir, const std::string& mode, int px, const std::string& head) {
    return write_file(dir + "/walls.json", R"({"screens": [
        {"name": "front", "lower_left": [-1.5, 0, -1.5], "lower_right": [1.5, 0, -1.5], "upper_left": [-1.5, 3, -1.5],
         "size": [)" + std::to_string(px) + ", " +
                                               std::to_string(px) + R"(], "mode": ")" + mode + R"("},
        {"name": "left", "lower_left": [-1.5, 0, 1.5], "lower_right": [-1.5, 0, -1.5], "upper_left": [-1.5, 3, 1.5],
         "size": [)" + std::to_string(px) + ", " +
                                               std::to_string(px) + R"(], "mode": ")" + mode + R"("}],
      "head": )" + head + "}");
}

// The CAVE's front wall and floor, small; the helicopter scene sits on the floor below the head.
const char* kFrontWall = R"({"name": "front", "lower_left": [-1.5, 0, -1.5], "lower_right": [1.5, 0, -1.5],
    "upper_left": [-1.5, 3, -1.5], "size": [96, 96], "mode": "anaglyph"})";
const char* kFloor = R"({"name": "floor", "lower_left": [-1.5, 0, 1.5], "lower_right": [1.5, 0, 1.5],
    "upper_left": [-1.5, 0, -1.5], "size": [128, 96], "mode": "side-by-side"})";

TEST(MultiScreen, EveryScreenInItsFolderWithItsStatsAndTheSamePixelsAsAlone) {
    const std::string dir = scratch_dir("display_room");
    const std::string room_file = write_file(dir + "/room.json", std::string(R"({"screens": [)") + kFrontWall + ", " +
                                                                     kFloor + R"(], "head": [0.3, 1.6, 0.2]})");
    const auto room = run_process({vergence_binary(), "demo", "helicopter", "--display", room_file, "--headless",
                                   "--frames", "3", "--out", dir + "/room"});
    ASSERT_EQ(room.exit_code, 0) << room.err;
    const json front = read_json(dir + "/room/front/stats.json"), floor = read_json(dir + "/room/floor/stats.json");
    EXPECT_EQ(front["screen"], "front");
    EXPECT_EQ(front["mode"], "anaglyph");
    EXPECT_EQ(front["eye_size"], json::array({96, 96}));
    EXPECT_EQ(front["frame_size"], json::array({96, 96}));
    EXPECT_EQ(floor["screen"], "floor");
    EXPECT_EQ(floor["mode"], "side-by-side");
    EXPECT_EQ(floor["eye_size"], json::array({128, 96}));
    EXPECT_EQ(floor["frame_size"], json::array({256, 96}));
    for (const char* screen : {"front", "floor"}) {
        EXPECT_EQ(read_json(dir + "/room/" + screen + "/stats.json")["frames"], 3) << screen;
        for (int i = 0; i < 3; ++i) {
            char name[32];
            std::snprintf(name, sizeof name, "/frame_%05d.png", i);
            auto img = runtime::read_png(dir + "/room/" + screen + name);
            ASSERT_TRUE(img) << screen << name;
            EXPECT_EQ(img->width, std::string(screen) == "front" ? 96 : 256);
        }
    }
    // The room's output folder holds the screens' folders, not frames of its own.
    EXPECT_FALSE(std::filesystem::exists(dir + "/room/frame_00000.png"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/room/stats.json"));
    // The floor sees the scene: its frames change as the rotor turns.
    EXPECT_NE(floor["frame_hashes"][0], floor["frame_hashes"][2]);

    // The floor alone, from the same head, draws the same frames: the scene's update and the
    // view state do not depend on which screens are drawn.
    const std::string alone =
        write_file(dir + "/floor.json", std::string(R"({"screens": [)") + kFloor + R"(], "head": [0.3, 1.6, 0.2]})");
    const auto one = run_process({vergence_binary(), "demo", "helicopter", "--display", alone, "--headless", "--frames",
                                  "3", "--out", dir + "/alone"});
    ASSERT_EQ(one.exit_code, 0) << one.err;
    EXPECT_EQ(read_json(dir + "/alone/floor/stats.json")["frame_hashes"], floor["frame_hashes"]);
}

TEST(MultiScreen, FlagsTheFileDecidesAreRefused) {
    const std::string dir = scratch_dir("display_flags");
    const std::string room_file =
        write_file(dir + "/room.json", std::string(R"({"screens": [)") + kFrontWall + R"(]})");
    for (const char* flag : {"--size", "--stereo", "--screen"}) {
        const std::string value = std::string(flag) == "--size"     ? "64x64"
                                  : std::string(flag) == "--stereo" ? "left"
                                                                    : "1,1,1";
        const auto r = run_process({vergence_binary(), "demo", "helicopter", "--display", room_file, flag, value,
                                    "--headless", "--out", dir + "/out"});
        EXPECT_EQ(r.exit_code, 2) << flag;
        EXPECT_NE(r.err.find(std::string(flag) + " does not go with --display"), std::string::npos) << r.err;
    }
    const auto cluster = run_process({vergence_binary(), "demo", "helicopter", "--cluster", "--headless"});
    EXPECT_NE(cluster.exit_code, 0);
    EXPECT_NE(cluster.err.find("--cluster needs --display"), std::string::npos) << cluster.err;
    const auto bad = run_process({vergence_binary(), "demo", "helicopter", "--display", dir + "/none.json"});
    EXPECT_NE(bad.exit_code, 0);
    EXPECT_NE(bad.err.find("none.json"), std::string::npos) << bad.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
}

// A line across the front/left seam. The scene: one long thin white box from A (behind the
// left wall) to B (behind the front wall), on black, lit by ambient light only; one eye (mono:
// the centre eye, at the head), off the room's centre.
const glm::dvec3 kA{-2.6, 1.1, -0.6}, kB{-0.6, 2.1, -2.6};
const glm::dvec3 kEye{0.4, 1.2, 0.3};
constexpr int kPixels = 240;

class SeamScene final : public Application {
public:
    std::string name() const override { return "seam"; }
    Status build(AppContext& app) override {
        runtime::Scene& scene = app.scene();
        scene.background = {0, 0, 0};
        scene.ambient_light = glm::vec3(1.0f);
        scene.directional_lights.clear();
        const glm::dvec3 d = kB - kA;
        const double length = glm::length(d);
        // The box's x axis along AB: a rotation taking x onto d, about their cross product.
        const glm::dvec3 x(1, 0, 0), u = glm::normalize(d);
        const glm::dquat q = glm::angleAxis(std::acos(glm::dot(x, u)), glm::normalize(glm::cross(x, u)));
        const glm::dmat4 at = glm::translate(glm::dmat4(1.0), (kA + kB) * 0.5) * glm::mat4_cast(q);
        auto& place = *scene.root().add(std::make_unique<runtime::Transform>("line place", at));
        runtime::Material m;
        m.ambient = m.diffuse = glm::vec3(1.0f);
        m.specular = glm::vec3(0.0f);
        place.add(std::make_unique<runtime::Shape>(
            "line", std::make_shared<const runtime::Mesh>(runtime::make_box(length, 0.03, 0.03)), m));
        return {};
    }
};

struct Wall {
    glm::dvec3 pa, pb, pc;  // lower left, lower right, upper left
    glm::dvec3 at(double u, double v) const { return pa + u * (pb - pa) + v * (pc - pa); }
};
const Wall kFront{{-1.5, 0, -1.5}, {1.5, 0, -1.5}, {-1.5, 3, -1.5}};
const Wall kLeft{{-1.5, 0, 1.5}, {-1.5, 0, -1.5}, {-1.5, 3, 1.5}};

// The line's pixels in each column of a wall's image, as points on the wall (tracking metres):
// the middle of each column's run of bright pixels.
std::vector<std::pair<double, glm::dvec3>> line_points(const runtime::Image& img, const Wall& wall) {
    std::vector<std::pair<double, glm::dvec3>> out;
    for (int x = 0; x < img.width; ++x) {
        double sum = 0;
        int count = 0;
        for (int y = 0; y < img.height; ++y)
            if (img.pixel(x, y)[0] > 128) {
                sum += y;
                ++count;
            }
        if (count == 0) continue;
        const double u = (x + 0.5) / img.width, v = 1.0 - (sum / count + 0.5) / img.height;
        out.emplace_back(u, wall.at(u, v));
    }
    return out;
}

TEST(MultiScreen, ALineAcrossTheSeamContinuesFromTheFrontWallOntoTheLeftWall) {
    const std::string dir = scratch_dir("display_seam");
    const std::string walls = two_walls(dir, "mono", kPixels, "[0.4, 1.2, 0.3]");
    SeamScene app;
    const std::string out = dir + "/out";
    std::vector<std::string> args = {"seam", "--display", walls, "--headless", "--frames",
                                     "1",    "--out",     out,   "--tracker",  "sim:still"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    ASSERT_EQ(vergence::run(app, static_cast<int>(argv.size()), argv.data()), 0);
    auto front = runtime::read_png(out + "/front/frame_00000.png");
    auto left = runtime::read_png(out + "/left/frame_00000.png");
    ASSERT_TRUE(front && left);
    ASSERT_EQ(front->width, kPixels);

    // Where the line must be seen: on the plane through the eye and the line, on each wall.
    const glm::dvec3 n = glm::normalize(glm::cross(kA - kEye, kB - kEye));
    const double pixel_m = 3.0 / kPixels;
    const auto on_front = line_points(*front, kFront), on_left = line_points(*left, kLeft);
    ASSERT_GT(on_front.size(), 40u) << "the line is not on the front wall";
    ASSERT_GT(on_left.size(), 40u) << "the line is not on the left wall";
    for (const auto& [u, p] : on_front) EXPECT_LT(std::abs(glm::dot(n, p - kEye)), 1.5 * pixel_m) << "front u " << u;
    for (const auto& [u, p] : on_left) EXPECT_LT(std::abs(glm::dot(n, p - kEye)), 1.5 * pixel_m) << "left u " << u;

    // At the seam (the vertical edge x = z = -1.5) the plane meets the edge at height y_seam;
    // the front wall's line reaches its left edge there, the left wall's its right edge.
    const glm::dvec3 edge(-1.5, 0, -1.5);
    const double y_seam = glm::dot(n, kEye - edge) / n.y;
    ASSERT_GT(y_seam, 0.3);
    ASSERT_LT(y_seam, 2.7);
    // Each wall's points nearest the seam, extrapolated to it along the wall (the line is
    // straight on each wall): a least-squares line through the 20 nearest columns.
    auto height_at = [](const std::vector<std::pair<double, glm::dvec3>>& pts, bool from_low_u, double u_edge) {
        std::vector<std::pair<double, double>> uv;
        for (const auto& [u, p] : pts) uv.emplace_back(u, p.y);
        if (!from_low_u) std::reverse(uv.begin(), uv.end());
        uv.resize(std::min<std::size_t>(uv.size(), 20));
        double su = 0, sy = 0, suu = 0, suy = 0;
        for (const auto& [u, y] : uv) {
            su += u;
            sy += y;
            suu += u * u;
            suy += u * y;
        }
        const double k = static_cast<double>(uv.size());
        const double slope = (k * suy - su * sy) / (k * suu - su * su);
        return (sy - slope * su) / k + slope * u_edge;
    };
    EXPECT_LT(on_front.front().first, 0.02) << "the front wall's line stops short of the seam";
    EXPECT_GT(on_left.back().first, 0.98) << "the left wall's line stops short of the seam";
    const double y_front = height_at(on_front, true, 0.0), y_left = height_at(on_left, false, 1.0);
    EXPECT_NEAR(y_front, y_seam, pixel_m);
    EXPECT_NEAR(y_left, y_seam, pixel_m);
    EXPECT_NEAR(y_front, y_left, pixel_m);
}

}  // namespace
}  // namespace vergence::test
