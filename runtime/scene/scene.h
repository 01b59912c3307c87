// A scene: the node tree, its lights, fog and background, and the behaviours that animate
// it. Lighting and fog are evaluated in world space, so they do not depend on the rig.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "base/time.h"
#include "runtime/audio/spatial_sound.h"
#include "runtime/scene/behavior.h"
#include "runtime/scene/node.h"

namespace vergence::runtime {

struct DirectionalLight {
    glm::vec3 direction{0, -1, 0};  // the direction the light travels, world space
    glm::vec3 color{1.0f};
};

struct PointLight {
    glm::vec3 position{0.0f};
    glm::vec3 color{1.0f};
    glm::vec3 attenuation{1, 0, 0};  // constant, linear, quadratic (Java 3D's PointLight)
};

// Fog on the radial distance d from the eye (OpenGL's fog equations):
// linear (end - d) / (end - start), exp e^(-density d), exp2 e^(-(density d)^2).
enum class FogMode { none, linear, exp, exp2 };

struct Fog {
    FogMode mode = FogMode::none;
    glm::vec3 color{0.7f};
    float start = 0, end = 100;  // linear
    float density = 0.05f;  // exp, exp2
};

std::string_view fog_mode_name(FogMode m);  // none, linear, exp, exp2

// Fog factor f in [0, 1] (1: no fog) for distance d; what the shader computes.
double fog_factor(const Fog& fog, double distance);

// A sound in the scene (Java 3D's PointSound): at its position in `at`'s coordinates (the
// world when null), heard from the centre eye when a run renders audio (`demo --audio`).
struct SceneSound {
    PointSound sound;
    const Node* at = nullptr;
};

inline constexpr int kMaxDirectionalLights = 4;
inline constexpr int kMaxPointLights = 4;

// One shape as drawn this frame.
struct DrawItem {
    const Shape* shape = nullptr;
    glm::dmat4 world{1.0};
    Bounds bounds;  // world space
};

class Scene {
public:
    Scene();
    Group& root() { return *root_; }
    const Group& root() const { return *root_; }

    glm::vec3 background{0.0f};  // linear RGB
    glm::vec3 ambient_light{0.2f};
    std::vector<DirectionalLight> directional_lights;
    std::vector<PointLight> point_lights;
    Fog fog;
    std::vector<SceneSound> sounds;

    Behavior* add_behavior(std::unique_ptr<Behavior> b);
    // Runs every behaviour for time t (called once per fixed update).
    void update(Time t);
    ViewBehavior* add_view_behavior(std::unique_ptr<ViewBehavior> b);
    // Runs every view behaviour for the frame's centre eye (before collect).
    void update_view(const Viewer& viewer);

    // Recomputes world bounds of every node, bottom up, and lists the visible shapes with
    // their world matrices. Switched-off subtrees are neither listed nor bounded.
    void collect(std::vector<DrawItem>& out);

private:
    Bounds visit(Node& n, const glm::dmat4& parent_world, std::vector<DrawItem>& out);
    std::unique_ptr<Group> root_;
    std::vector<std::unique_ptr<Behavior>> behaviors_;
    std::vector<std::unique_ptr<ViewBehavior>> view_behaviors_;
};

}  // namespace vergence::runtime
