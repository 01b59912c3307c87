// `vergence pick (<scene> | --model FILE) [--clip NAME] [--time T] --ray OX,OY,OZ,DX,DY,DZ
// [--all] [--json]`: one ray into a demo scene or a glTF model posed at a time, through the
// same pick world the runtime uses; the hits in world coordinates.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "application/cli_flags.h"
#include "application/options.h"
#include "interaction/pick_world.h"
#include "runtime/gltf/gltf_scene.h"
#include "sims/scenes/demo_scenes.h"

namespace vergence::app {

using namespace vergence::application;
namespace {

struct PickOptions {
    std::string scene, model, clip, ray;
    double time_s = 0;
    bool all = false, both_sides = false, json = false;
};

double largest_component(const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); }

int run_pick(const PickOptions& o) {
    if (o.scene.empty() == o.model.empty()) return fail("pick: give a demo scene or --model FILE (one of them)");
    if (Status s = runtime::check_pose_time("--time", o.time_s); !s) return fail(s.error().message);
    auto ray = parse_numbers<6>("--ray", o.ray);
    if (!ray) return fail(ray.error().message);
    const glm::dvec3 origin((*ray)[0], (*ray)[1], (*ray)[2]);
    // Bullet's coordinates are 32-bit floats.
    if (!(largest_component(origin) <= std::numeric_limits<float>::max()))
        return fail("--ray " + o.ray + ": the origin is past the 32-bit float range (3.4e38) the pick world holds");
    // Scaled by its largest component first, a direction of 1e-300 or 1e300 normalizes too.
    const double largest = largest_component(glm::dvec3((*ray)[3], (*ray)[4], (*ray)[5]));
    if (!(largest > 0)) return fail("--ray " + o.ray + ": the direction must not be zero");
    const glm::dvec3 dir = glm::normalize(glm::dvec3((*ray)[3], (*ray)[4], (*ray)[5]) / largest);
    std::unique_ptr<runtime::Scene> scene;
    if (!o.model.empty()) {
        auto loaded = runtime::load_model_and_clip(o.model, o.clip);
        if (!loaded) return fail(loaded.error().message);
        for (const std::string& w : loaded->model.warnings) std::fprintf(stderr, "vergence: warning: %s\n", w.c_str());
        if (Status s = loaded->model.check_pose(loaded->clip, o.time_s, o.model); !s) return fail(s.error().message);
        scene = std::make_unique<runtime::Scene>();
        runtime::GltfSceneOptions so;
        so.clip = loaded->clip;
        auto* animator = runtime::GltfAnimator::add(
            *scene, scene->root(), std::make_shared<const runtime::GltfModel>(std::move(loaded->model)), so);
        animator->pose_at(o.time_s);
        for (const auto& part : animator->skinned())
            if (Status s = runtime::check_finite(part.deformed, o.model + ": node " + std::to_string(part.node)); !s)
                return fail(s.error().message);
    } else {
        if (!o.clip.empty()) return fail("--clip is for --model");
        const sims::DemoInfo* info = sims::find_demo(o.scene);
        if (!info) return fail("unknown scene '" + o.scene + "' (vergence demo --list)");
        scene = std::move(info->build().scene);
        scene->update(from_seconds(o.time_s));
    }
    interaction::PickWorld world;
    world.sync(*scene);
    interaction::PickOptions po;
    po.all = o.all;
    po.both_sides = o.both_sides;
    const auto hits = world.pick({origin, dir}, po);
    if (o.json) {
        nlohmann::ordered_json j;  // the fields in the documented order
        j["hits"] = nlohmann::ordered_json::array();
        for (const auto& h : hits) {
            nlohmann::ordered_json e;
            e["node"] = h.node;
            e["distance"] = h.distance;
            e["point"] = {h.point.x, h.point.y, h.point.z};
            e["normal"] = {h.normal.x, h.normal.y, h.normal.z};
            e["triangle"] = h.triangle;
            j["hits"].push_back(std::move(e));
        }
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }
    if (hits.empty()) std::printf("no hit\n");
    for (const auto& h : hits)
        std::printf("%s: distance %.6f at (%.6f, %.6f, %.6f), normal (%.4f, %.4f, %.4f), triangle %d%s\n",
                    h.node.c_str(), h.distance, h.point.x, h.point.y, h.point.z, h.normal.x, h.normal.y, h.normal.z,
                    h.triangle, h.back_face ? " (back face)" : "");
    return 0;
}

}  // namespace

Command add_pick_command(CLI::App& cli) {
    auto s = std::make_shared<TypedOptions<PickOptions>>();
    PickOptions& pick = s->options;
    auto* pk = cli.add_subcommand("pick", "Cast one ray into a demo scene or a glTF model and print the hits");
    pk->add_option("scene", pick.scene, "A demo scene (vergence demo --list)");
    pk->add_option("--model", pick.model, "A glTF 2.0 model instead of a scene");
    pk->add_option("--clip", pick.clip, "The model's animation (default: its first)");
    s->numbers.number(*pk, "--time", pick.time_s, kTimeRange, "Seconds into the scene or clip");
    pk->add_option("--ray", pick.ray, "OX,OY,OZ,DX,DY,DZ in world coordinates")->required();
    pk->add_flag("--all", pick.all, "Every hit, nearest first (default: the nearest)");
    pk->add_flag("--both-sides", pick.both_sides, "Hit single-sided faces from behind too");
    pk->add_flag("--json", pick.json,
                 "Print {\"hits\": [{\"node\", \"distance\", \"point\", \"normal\", \"triangle\"}]}");
    return {pk, run_after_numbers(s, run_pick)};
}

}  // namespace vergence::app
