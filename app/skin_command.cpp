// `vergence skin --model FILE [--clip NAME] --time T [--method lbs|dqs] [--json]`: the
// CPU-skinned mesh of a glTF model at time T, in world coordinates, each skinned primitive's
// vertices in glTF order. A user checks a rig with it; tests compare it with a reference.
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "application/cli_flags.h"
#include "application/options.h"
#include "runtime/gltf/gltf_model.h"

namespace vergence::app {

using namespace vergence::application;
namespace {

struct SkinOptions {
    std::string model, clip, method = "lbs";
    double time_s = 0;
    bool json = false;
};

int run_skin(const SkinOptions& o) {
    if (Status s = runtime::check_pose_time("--time", o.time_s); !s) return fail(s.error().message);
    auto loaded = runtime::load_model_and_clip(o.model, o.clip);
    if (!loaded) return fail(loaded.error().message);
    for (const std::string& w : loaded->model.warnings) std::fprintf(stderr, "vergence: warning: %s\n", w.c_str());
    const runtime::GltfModel* model = &loaded->model;
    const int clip = loaded->clip;
    if (Status s = model->check_pose(clip, o.time_s, o.model); !s) return fail(s.error().message);
    const auto posed = model->pose_skinned(
        clip, o.time_s, o.method == "dqs" ? runtime::SkinningMethod::dqs : runtime::SkinningMethod::lbs);
    if (posed.empty()) return fail(o.model + ": no skinned mesh (no node has both a mesh with joints and a skin)");
    for (const auto& p : posed)
        if (Status s = runtime::check_finite(p.vertices, o.model + ": mesh " + p.name); !s)
            return fail(s.error().message);
    if (o.json) {
        nlohmann::json j;
        j["meshes"] = nlohmann::json::array();
        for (const auto& p : posed) {
            nlohmann::json m;
            m["name"] = p.name;
            std::vector<double> pos, nor;
            for (const auto& v : p.vertices.positions) pos.insert(pos.end(), {v.x, v.y, v.z});
            for (const auto& v : p.vertices.normals) nor.insert(nor.end(), {v.x, v.y, v.z});
            m["positions"] = pos;
            m["normals"] = nor;
            j["meshes"].push_back(std::move(m));
        }
        std::printf("%s\n", j.dump().c_str());
        return 0;
    }
    const std::string clip_name = clip < 0 ? "(rest)"
                                  : model->animations[static_cast<std::size_t>(clip)].name.empty()
                                      ? "(unnamed)"
                                      : model->animations[static_cast<std::size_t>(clip)].name;
    std::printf("%s: clip %s at %.3f s, %s\n", o.model.c_str(), clip_name.c_str(), o.time_s, o.method.c_str());
    for (const auto& p : posed) {
        glm::vec3 lo(1e30f), hi(-1e30f);
        for (const auto& v : p.vertices.positions) {
            lo = glm::min(lo, v);
            hi = glm::max(hi, v);
        }
        std::printf("  %s: %zu vertices, world box (%.4f, %.4f, %.4f) .. (%.4f, %.4f, %.4f)\n", p.name.c_str(),
                    p.vertices.positions.size(), lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
        const std::size_t show = std::min<std::size_t>(p.vertices.positions.size(), 4);
        for (std::size_t i = 0; i < show; ++i) {
            const auto& v = p.vertices.positions[i];
            std::printf("    %zu: %.6f %.6f %.6f\n", i, v.x, v.y, v.z);
        }
    }
    return 0;
}

}  // namespace

Command add_skin_command(CLI::App& cli) {
    auto s = std::make_shared<TypedOptions<SkinOptions>>();
    SkinOptions& skin = s->options;
    auto* sk = cli.add_subcommand("skin", "Print a glTF model's CPU-skinned meshes at a time");
    sk->add_option("--model", skin.model, "A glTF 2.0 file (.gltf or .glb)")->required();
    sk->add_option("--clip", skin.clip, "The animation (default: the model's first)");
    s->numbers.number(*sk, "--time", skin.time_s, kTimeRange, "Seconds into the clip")->required();
    sk->add_option("--method", skin.method, "lbs (linear blend) or dqs (dual quaternion)")
        ->check(CLI::IsMember({"lbs", "dqs"}))
        ->capture_default_str();
    sk->add_flag("--json", skin.json, "Print {\"meshes\": [{\"name\", \"positions\", \"normals\"}]}");
    return {sk, run_after_numbers(s, run_skin)};
}

}  // namespace vergence::app
