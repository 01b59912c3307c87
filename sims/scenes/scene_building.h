// Small helpers the demo scenes share for placing shapes.
#pragma once

#include <memory>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/animation/interpolators.h"
#include "runtime/scene/node.h"

namespace vergence::sims {

inline runtime::Material matte(glm::vec3 color) {
    runtime::Material m;
    m.ambient = color;
    m.diffuse = color;
    return m;
}

inline runtime::Material shiny(glm::vec3 color, float shininess = 48.0f) {
    runtime::Material m = matte(color);
    m.specular = glm::vec3(0.4f);
    m.shininess = shininess;
    return m;
}

// Adds a transform group under `parent` placing its children by `m`.
inline runtime::Transform* place(runtime::Group& parent, std::string name, const glm::dmat4& m) {
    return parent.add(std::make_unique<runtime::Transform>(std::move(name), m));
}

inline runtime::Shape* add_shape(runtime::Group& parent, std::string name, std::shared_ptr<const runtime::Mesh> mesh,
                                 const runtime::Material& material) {
    return parent.add(std::make_unique<runtime::Shape>(std::move(name), std::move(mesh), material));
}

inline glm::dmat4 translation(double x, double y, double z) {
    return glm::translate(glm::dmat4(1.0), glm::dvec3(x, y, z));
}

}  // namespace vergence::sims
