// `vergence rig`: the rig's eyes for one head position, as JSON or as a table; for one screen
// or for every screen of a display file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <CLI/CLI.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "application/cli_flags.h"
#include "application/display_file.h"
#include "application/options.h"
#include "stereo/rig.h"

namespace vergence::app {

using namespace vergence::application;
namespace {

struct RigOptions {
    bool json = false;
    double ipd_mm = 63.0;
    bool ipd_given = false;  // a display file's ipd_mm gives way to --ipd
    std::string display;  // a display file instead of --screen
    std::optional<std::array<double, 3>> screen;
    std::optional<std::array<double, 3>> head;
    std::optional<double> convergence_m;
    double near_m = 0.05, far_m = 100.0;
    bool hmd = false;
    std::optional<std::array<double, 4>> fov_deg;  // L, R, U, D
};

nlohmann::json matrix_json(const glm::dmat4& m) {
    nlohmann::json a = nlohmann::json::array();
    const double* p = glm::value_ptr(m);  // column-major, as OpenGL takes it
    for (int i = 0; i < 16; ++i) a.push_back(p[i]);
    return a;
}

nlohmann::json eye_json(const stereo::Eye& e) {
    return {{"name", std::string(stereo::eye_name(e.name))},
            {"position", {e.position.x, e.position.y, e.position.z}},
            {"view", matrix_json(e.view)},
            {"projection", matrix_json(e.projection)},
            {"frustum",
             {{"left", e.frustum.left},
              {"right", e.frustum.right},
              {"bottom", e.frustum.bottom},
              {"top", e.frustum.top},
              {"near", e.frustum.near},
              {"far", e.frustum.far}}}};
}

// The eyes as `vergence rig --json` prints them (docs/FORMATS.md): left, then right.
nlohmann::json eyes_json(const stereo::EyeViews& eyes) { return {eye_json(eyes.left), eye_json(eyes.right)}; }

void print_eye(const stereo::Eye& e) {
    std::printf("%s eye at (%.6f, %.6f, %.6f)\n", std::string(stereo::eye_name(e.name)).c_str(), e.position.x,
                e.position.y, e.position.z);
    std::printf("  frustum left %.6f right %.6f bottom %.6f top %.6f near %.6f far %.6f\n", e.frustum.left,
                e.frustum.right, e.frustum.bottom, e.frustum.top, e.frustum.near, e.frustum.far);
    for (const char* what : {"view", "projection"}) {
        const glm::dmat4& m = what[0] == 'v' ? e.view : e.projection;
        std::printf("  %s (rows):\n", what);
        for (int r = 0; r < 4; ++r) std::printf("    % .6f % .6f % .6f % .6f\n", m[0][r], m[1][r], m[2][r], m[3][r]);
    }
}

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

void apply_viewing(const RigOptions& o, stereo::StereoRig& rig) {
    rig.set_convergence(o.convergence_m);
    rig.set_clip(o.near_m, o.far_m);
}

// Every screen of a display file from one head: --head, else the file's head, else the origin.
int run_display_rig(const RigOptions& o) {
    auto display = load_display_file(o.display);
    if (!display) return fail(display.error().message);
    stereo::StereoRig rig = display_rig(*display);
    if (o.ipd_given) rig.set_ipd(o.ipd_mm / 1000.0);
    apply_viewing(o, rig);
    const glm::dvec3 head =
        o.head ? glm::dvec3((*o.head)[0], (*o.head)[1], (*o.head)[2]) : display->head.value_or(glm::dvec3(0.0));
    // Kooima's frustum divides by the head's distance from each screen's plane.
    for (std::size_t i = 0; i < rig.screen_count(); ++i)
        if (rig.screen(i).distance(head) < 0.001)
            return fail("--head: the head must be in front of every screen (at least 0.001 m); it is " +
                        std::to_string(rig.screen(i).distance(head)) + " m from screen \"" + display->screens[i].name +
                        "\" of " + o.display);
    nlohmann::json screens = nlohmann::json::array();
    for (std::size_t i = 0; i < rig.screen_count(); ++i) {
        const stereo::EyeViews eyes = rig.eyes(head, glm::dquat(1, 0, 0, 0), i);
        if (o.json) {
            screens.push_back({{"name", display->screens[i].name}, {"eyes", eyes_json(eyes)}});
        } else {
            std::printf("screen %s\n", display->screens[i].name.c_str());
            print_eye(eyes.left);
            print_eye(eyes.right);
        }
    }
    if (o.json) std::printf("%s\n", nlohmann::json{{"screens", screens}}.dump(2).c_str());
    return 0;
}

// Each number's own range is checked where the flags are read (add_rig_command, parse_number);
// here, how they must relate.
int run_rig(const RigOptions& o) {
    if (!(o.far_m > o.near_m)) return fail("--far must be greater than --near");
    if (!o.display.empty()) return run_display_rig(o);

    stereo::StereoRig rig;
    glm::dvec3 head{0.0};
    if (o.hmd) {
        const std::array<double, 4> f = o.fov_deg.value_or(std::array<double, 4>{-45, 45, 45, -45});
        if (!(f[0] < f[1] && f[3] < f[2]) ||
            !std::all_of(f.begin(), f.end(), [](double a) { return std::abs(a) < 90; }))
            return fail("--fov L,R,U,D: need left < right and down < up, each within (-90, 90) degrees");
        const stereo::FovAngles fov{radians(f[0]), radians(f[1]), radians(f[2]), radians(f[3])};
        rig = stereo::StereoRig::for_hmd(fov, fov);
        if (o.head) head = {(*o.head)[0], (*o.head)[1], (*o.head)[2]};
    } else {
        const auto s = o.screen.value_or(kDefaultScreen);
        rig = stereo::StereoRig::for_screen(stereo::centred_screen(s[0], s[1]));
        head = o.head ? glm::dvec3((*o.head)[0], (*o.head)[1], (*o.head)[2]) : glm::dvec3(0, 0, s[2]);
        // Kooima's frustum divides by the head's distance from the screen's plane.
        if (head.z < 0.001) return fail("--head: the head must be in front of the screen (z at least 0.001 m)");
    }
    rig.set_ipd(o.ipd_mm / 1000.0);
    apply_viewing(o, rig);
    const stereo::EyeViews eyes = rig.eyes(head, glm::dquat(1, 0, 0, 0));
    if (o.json) {
        const nlohmann::json j = {{"eyes", eyes_json(eyes)}};
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        print_eye(eyes.left);
        print_eye(eyes.right);
    }
    return 0;
}

}  // namespace

Command add_rig_command(CLI::App& cli) {
    struct State {
        RigOptions rig;
        std::string screen, head, fov;
        NumericFlags numbers;
    };
    auto s = std::make_shared<State>();
    RigOptions& rig = s->rig;
    auto* r = cli.add_subcommand("rig", "Print the stereo rig's eyes for one head position");
    r->add_flag("--json", rig.json, "Print JSON");
    auto* ri = s->numbers.number(*r, "--ipd", rig.ipd_mm, kIpdRange, "Interpupillary distance, mm");
    auto* rs = r->add_option("--screen", s->screen, "Screen W,H,D (default 0.6,0.3375,0.65)");
    auto* rd = r->add_option("--display", rig.display,
                             "A display file (docs/FORMATS.md): every screen's eyes, instead of --screen");
    r->add_option("--head", s->head, "Head position X,Y,Z in metres (default 0,0,D; a display file's head)");
    s->numbers.number(*r, "--convergence", rig.convergence_m, kConvergenceRange,
                      "Zero-parallax distance from the eyes, m");
    s->numbers.number(*r, "--near", rig.near_m, {0.001, 1000, "m"}, "Near clip distance, m");
    s->numbers.number(*r, "--far", rig.far_m, {0.001, 1e6, "m"}, "Far clip distance, m (beyond --near)");
    auto* rh = r->add_flag("--hmd", rig.hmd, "A head-mounted display instead of a screen");
    auto* rf = r->add_option("--fov", s->fov, "HMD field of view L,R,U,D in degrees (left, down negative)");
    rh->excludes(rs);
    rf->needs(rh);
    return {r, [s, ri, rs, rd, rh] {
                if (auto st = s->numbers.check(); !st) return fail(st.error().message);
                if (rd->count() > 0 && rs->count() > 0)
                    return fail("--display and --screen: the display file gives the screens; give one or the other");
                if (rd->count() > 0 && rh->count() > 0)
                    return fail(
                        "--display and --hmd: a display file's screens are not a head-mounted display; give "
                        "one or the other");
                if (rd->count() > 0 && s->rig.display.empty())
                    return fail("--display: expected a display file, FILE.json");
                s->rig.ipd_given = ri->count() > 0;
                if (!s->screen.empty()) {
                    auto v = parse_numbers<3>("--screen", s->screen, kScreenComponents);
                    if (!v) return fail(v.error().message);
                    s->rig.screen = *v;
                }
                if (!s->head.empty()) {
                    constexpr NumberRange kPlace{-1000, 1000, "m"};
                    auto v = parse_numbers<3>("--head", s->head, {{{"X", kPlace}, {"Y", kPlace}, {"Z", kPlace}}});
                    if (!v) return fail(v.error().message);
                    s->rig.head = *v;
                }
                if (!s->fov.empty()) {
                    constexpr NumberRange kAngle{-90, 90, "degrees"};
                    auto v = parse_numbers<4>("--fov", s->fov,
                                              {{{"L", kAngle}, {"R", kAngle}, {"U", kAngle}, {"D", kAngle}}});
                    if (!v) return fail(v.error().message);
                    s->rig.fov_deg = *v;
                }
                return run_rig(s->rig);
            }};
}

}  // namespace vergence::app
