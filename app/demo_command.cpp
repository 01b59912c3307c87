// `vergence demo`: picks a demo scene (sims/scenes, each an application on the public API,
// sims/scenes/demo_app.h) with its scene flags, and runs it with the run's flags like any
// application (application/run_options.h); also the run command that record and replay keep.
#include "app/demo_command.h"

#include <cstdio>
#include <memory>
#include <optional>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "sims/scenes/demo_app.h"

namespace vergence::app {

using namespace vergence::application;

namespace {

// The scene and what only some scenes take.
struct SceneChoice {
    std::string scene = "helicopter";
    bool list = false;
    std::string model, clip;  // demo gltf: the glTF file and its animation
    std::string skinning = "lbs";  // demo gltf: lbs (on the GPU) or dqs (on the CPU)
    std::size_t particles = 0;  // demo sparkler: about this many sparks alive (0: the scene's default)
    bool particle_quads = false;  // demo sparkler: quads built on the CPU, not instanced sprites
    NumericFlags numbers;
};

void add_scene_options(CLI::App& d, SceneChoice& c) {
    auto last = [](CLI::Option* o) { o->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); };
    d.add_option("scene", c.scene, "Scene to show (vergence demo --list)");
    d.add_flag("--list", c.list, "List the demo scenes");
    last(d.add_option("--model", c.model, "demo gltf: a glTF 2.0 model (.gltf or .glb)"));
    last(d.add_option("--clip", c.clip, "demo gltf: the animation to play (default: the model's first)"));
    last(d.add_option("--skinning", c.skinning,
                      "demo gltf: lbs (linear blend, on the GPU) or dqs (dual quaternion, on the CPU)")
             ->check(CLI::IsMember({"lbs", "dqs"})));
    c.numbers.whole(d, "--particles", c.particles, 1, 10'000'000, "demo sparkler: about N sparks alive (default 2000)");
    d.add_flag("--particle-quads", c.particle_quads,
               "demo sparkler: draw the sparks as quads built on the CPU each frame instead of instanced sprites "
               "(the earlier path, for comparison)");
}

// What the flags say of the scene, checked before anything opens; the error to print.
std::optional<std::string> scene_problem(const SceneChoice& c, const sims::DemoInfo* info) {
    if (!info && c.scene != "gltf") {
        std::string names;
        for (const auto& d : sims::demo_scenes()) names += (names.empty() ? "" : ", ") + std::string(d.name);
        return "unknown scene '" + c.scene + "'; choose one of: " + names + ", gltf (vergence demo --list)";
    }
    if (c.scene == "gltf" && c.model.empty()) return "demo gltf needs --model FILE (a .gltf or .glb)";
    if (c.scene != "gltf" && (!c.model.empty() || !c.clip.empty())) return "--model and --clip are for demo gltf";
    if (c.particles && c.scene != "sparkler") return "--particles is for demo sparkler";
    if (c.particle_quads && c.scene != "sparkler") return "--particle-quads is for demo sparkler";
    return std::nullopt;
}

// The scene's application; a glTF model is loaded and checked now, before any window opens.
Result<std::unique_ptr<Application>> demo_application(const SceneChoice& c) {
    const sims::DemoInfo* info = sims::find_demo(c.scene);
    if (auto problem = scene_problem(c, info)) return Error{*problem};
    if (c.scene == "gltf") {
        auto s = sims::build_gltf(c.model, c.clip, c.skinning == "dqs");
        if (!s) return s.error();
        return std::unique_ptr<Application>(sims::demo_app(c.scene, std::move(*s)));
    }
    if (c.particles || c.particle_quads) {
        const std::size_t n = c.particles ? c.particles : sims::kSparklerParticles;
        const bool instanced = !c.particle_quads;
        return std::unique_ptr<Application>(std::make_unique<sims::DemoApp>(
            c.scene, [n, instanced] { return sims::build_sparkler_with(n, instanced); }));
    }
    return std::unique_ptr<Application>(std::make_unique<sims::DemoApp>(c.scene, info->build));
}

void list_demos() {
    for (const auto& d : sims::demo_scenes())
        std::printf("%-12s %s\n", std::string(d.name).c_str(), std::string(d.description).c_str());
    std::printf("%-12s %s\n", "gltf", "any glTF 2.0 model (--model FILE [--clip NAME]), animated");
}

}  // namespace

Result<PreparedRun> parse_demo_run(const std::vector<std::string>& words, const std::string& context,
                                   const std::vector<std::string>& typed) {
    if (words.empty() || words.front() != "demo")
        return Error{context + ": expected a demo command ('demo <scene> ...')"};
    auto choice = std::make_shared<SceneChoice>();
    auto options = parse_run_words(
        std::vector<std::string>(words.begin() + 1, words.end()), context, typed,
        [choice](CLI::App& d) { add_scene_options(d, *choice); },
        [choice]() -> Status {
            if (choice->list) return Error{"--list is not a demo to run"};
            return choice->numbers.check();
        });
    if (!options) return options.error();
    auto app = demo_application(*choice);
    if (!app) return app.error();
    PreparedRun run{std::move(*options), std::move(*app), nullptr};
    run.app = run.owned.get();
    return run;
}

Command add_demo_command(CLI::App& cli) {
    struct State {
        SceneChoice choice;
        RunOptions options;
        RunFlags flags;
    };
    auto s = std::make_shared<State>();
    auto* d = cli.add_subcommand("demo", "Run a demo scene in stereo, in a window or headless to PNG");
    add_scene_options(*d, s->choice);
    add_run_options(*d, s->options, s->flags, "<scene>");
    return {d, [s] {
                if (s->choice.list) {
                    list_demos();
                    return 0;
                }
                if (auto st = s->choice.numbers.check(); !st) return fail(st.error().message);
                if (auto st = finish_run_options(s->options, s->flags, s->flags.update_rate->count() > 0); !st)
                    return fail(st.error().message);
                auto app = demo_application(s->choice);
                if (!app) return fail(app.error().message);
                return run_application(**app, s->options);
            }};
}

}  // namespace vergence::app
