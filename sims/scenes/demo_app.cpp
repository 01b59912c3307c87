#include "sims/scenes/demo_app.h"

#include "application/standard_controls.h"

namespace vergence::sims {

Status DemoApp::build(AppContext& app) {
    DemoScene demo = build_();
    // A collision is felt in the right hand (a headset's controller; nothing elsewhere).
    if (demo.on_collision_entry) *demo.on_collision_entry = [&app] { app.pulse("hand", 0.05, 0.8); };
    app.set_scene(std::move(demo.scene));
    app.platform() = demo.platform;
    StandardControls::bind(app);
    return {};
}

void DemoApp::fixed_update(AppContext& app, const StepTime& step) { StandardControls::fly(app, step.dt_s); }

std::unique_ptr<DemoApp> demo_app(std::string name, DemoScene built) {
    auto scene = std::make_shared<DemoScene>(std::move(built));
    return std::make_unique<DemoApp>(std::move(name), [scene] { return std::move(*scene); });
}

}  // namespace vergence::sims
