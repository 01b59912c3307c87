// The demo scenes as applications on the public API (application/application.h): each builds
// its scene, binds the demo's controls (application/standard_controls.h) and flies the viewer
// with them. `vergence demo <scene>` only picks one.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "application/application.h"
#include "sims/scenes/demo_scenes.h"

namespace vergence::sims {

class DemoApp final : public Application {
public:
    // `build` makes the scene and where the viewer stands, once, in build().
    DemoApp(std::string name, std::function<DemoScene()> build) : name_(std::move(name)), build_(std::move(build)) {}
    std::string name() const override { return name_; }
    Status build(AppContext& app) override;
    void fixed_update(AppContext& app, const StepTime& step) override;

private:
    std::string name_;
    std::function<DemoScene()> build_;
};

// A scene built already (a glTF model, loaded and checked before anything opens).
std::unique_ptr<DemoApp> demo_app(std::string name, DemoScene built);

}  // namespace vergence::sims
