// Hello, Vergence: the textbook's first scene as an application of your own. A red cube and a
// blue sphere on a wooden table, lit by the sun; the cube spins on an Alpha (Java 3D's
// RotationInterpolator), the tracked hand turns it with pick-rotate while the left trigger is
// held (the mouse's left button does the same in a window), and the controller's a button
// toggles between stereo and mono; `--spin S`, a flag of its own, sets how long a turn takes.
// Every display, tracker, controller, record and replay comes from vergence::run: `hello --help`.
#include <memory>

#include <CLI/CLI.hpp>

#include "application/application.h"
#include "runtime/animation/interpolators.h"
#include "runtime/scene/shapes.h"

namespace v = vergence;
using v::runtime::Transform;

class Hello final : public v::Application {
public:
    std::string name() const override { return "hello"; }

    // Parsed with the run's flags, kept in the sessions it records, parsed again by replay.
    void add_options(CLI::App& cli) override {
        cli.add_option("--spin", spin_s_, "Seconds the cube takes to turn once (default 8)");
    }
    v::Status check_options() override {
        if (spin_s_ >= 0.5 && spin_s_ <= 3600) return {};
        return v::Error{"--spin " + std::to_string(spin_s_) + ": expected 0.5 to 3600 seconds"};
    }

    v::Status build(v::AppContext& app) override {
        v::runtime::Scene& scene = app.scene();
        scene.background = {0.12f, 0.13f, 0.16f};
        scene.ambient_light = glm::vec3(0.25f);
        scene.directional_lights = {{{-0.4f, -0.8f, -0.5f}, {1.0f, 0.97f, 0.9f}}};
        // Ten world units per tracking metre: the 0.6 m screen spans x from -3 to 3 at z = 0.
        app.platform().world_units_per_metre = 10.0;

        auto& table = *scene.root().add(std::make_unique<Transform>("table place", at(0, -1.3, 0)));
        add(table, "table", v::runtime::make_box(2.5, 0.1, 0.8), {0.45f, 0.32f, 0.22f});
        // The cube: its place moves when picked (writable), its spin turns it once every spin_s_.
        auto& cube_place = *scene.root().add(std::make_unique<Transform>("cube place", at(-1.2, -0.8, 0)));
        cube_place.set_writable(true);
        auto* spin = cube_place.add(std::make_unique<Transform>("cube spin"));
        add(*spin, "cube", v::runtime::make_box(0.4, 0.4, 0.4), {0.9f, 0.15f, 0.1f});
        v::runtime::Alpha::Params turn;
        turn.increasing = v::from_seconds(spin_s_);
        scene.add_behavior(std::make_unique<v::runtime::RotationInterpolator>(v::runtime::Alpha(turn), spin));
        auto& sphere_place = *scene.root().add(std::make_unique<Transform>("sphere place", at(1.2, -0.7, 0)));
        add(sphere_place, "sphere", v::runtime::make_sphere(0.5), {0.15f, 0.35f, 0.9f});

        // Inputs by name, whatever pad is plugged in: a toggles stereo, the left trigger rotates.
        stereo_ = app.output_mode();
        app.on_press(v::devices::GamepadButton::a, [this, &app] {
            const bool mono = app.output_mode() == v::stereo::OutputMode::mono;
            app.set_output_mode(mono ? stereo_ : v::stereo::OutputMode::mono);
        });
        app.hold(v::devices::GamepadAxis::lefttrigger, v::interaction::Manipulation::rotate);
        return {};
    }

private:
    static glm::dmat4 at(double x, double y, double z) { return glm::translate(glm::dmat4(1.0), {x, y, z}); }
    static void add(v::runtime::Group& parent, const char* name, v::runtime::Mesh mesh, glm::vec3 colour) {
        v::runtime::Material m;
        m.ambient = m.diffuse = colour;
        m.specular = glm::vec3(0.4f);
        parent.add(
            std::make_unique<v::runtime::Shape>(name, std::make_shared<const v::runtime::Mesh>(std::move(mesh)), m));
    }
    double spin_s_ = 8;
    v::stereo::OutputMode stereo_ = v::stereo::OutputMode::anaglyph;
};

int main(int argc, char** argv) {
    Hello hello;
    return vergence::run(hello, argc, argv);
}
