// The demo scenes, each a small function that builds a scene graph, and where each puts
// the viewer (the view platform that maps tracking space into the scene).
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "base/result.h"

#include "runtime/effects/particles.h"
#include "runtime/scene/scene.h"
#include "runtime/view_platform.h"

namespace vergence::sims {

struct DemoScene {
    std::unique_ptr<runtime::Scene> scene;
    runtime::ViewPlatform platform;
    // A scene whose shapes collide calls this on each collision entry (set it before the
    // first step); it lives in one of the scene's behaviours.
    std::function<void()>* on_collision_entry = nullptr;
};

struct DemoInfo {
    std::string_view name;
    std::string_view description;
    DemoScene (*build)();
};

std::span<const DemoInfo> demo_scenes();
const DemoInfo* find_demo(std::string_view name);  // nullptr when unknown

// The scenes themselves (sims/scenes/<name>.cpp).
DemoScene build_helicopter();
DemoScene build_landscape();
DemoScene build_morph();
DemoScene build_skinned();
DemoScene build_collision();
DemoScene build_pick();
inline constexpr std::size_t kSparklerParticles = 2000;
DemoScene build_sparkler();  // about kSparklerParticles sparks alive
// `instanced` false: the sparks as quads built on the CPU each frame (for comparison).
DemoScene build_sparkler_with(std::size_t particles, bool instanced = true);
// The sparkler's emitter for about `particles` alive (at the origin).
runtime::EmitterParams sparkler_emitter(std::size_t particles);
DemoScene build_lod();
// `vergence demo gltf --model FILE [--clip NAME]`: any glTF 2.0 model, its clip looping.
Result<DemoScene> build_gltf(const std::string& path, const std::string& clip, bool dqs = false);

}  // namespace vergence::sims
