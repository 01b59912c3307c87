#include "runtime/effects/particles.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace vergence::runtime {

ParticleSystem::ParticleSystem(const EmitterParams& params, std::uint64_t seed) : params_(params), state_(seed) {}

double ParticleSystem::uniform() {
    // SplitMix64.
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

double ParticleSystem::reeves() { return 2.0 * uniform() - 1.0; }

void ParticleSystem::advance(double dt) {
    const double k = params_.drag;
    const double a = std::exp(-k * dt);
    const double c = k > 0 ? (1 - a) / k : dt;  // how far a unit velocity carries
    const double e = k > 0 ? (dt - c) / k : dt * dt / 2;  // how far a unit acceleration does
    const glm::vec3 g = params_.gravity;
    const float fa = static_cast<float>(a), fc = static_cast<float>(c);
    const glm::vec3 cg = g * static_cast<float>(c), eg = g * static_cast<float>(e);
    const std::size_t n = p_.x.size();
    float* __restrict x = p_.x.data();
    float* __restrict y = p_.y.data();
    float* __restrict z = p_.z.data();
    float* __restrict vx = p_.vx.data();
    float* __restrict vy = p_.vy.data();
    float* __restrict vz = p_.vz.data();
    for (std::size_t i = 0; i < n; ++i) {
        x[i] += fc * vx[i] + eg.x;
        y[i] += fc * vy[i] + eg.y;
        z[i] += fc * vz[i] + eg.z;
        vx[i] = fa * vx[i] + cg.x;
        vy[i] = fa * vy[i] + cg.y;
        vz[i] = fa * vz[i] + cg.z;
    }
    time_ += dt;
}

void ParticleSystem::step(double dt) {
    advance(dt);
    // Deaths: the last particle moves into the dead one's slot.
    ParticleArrays& p = p_;
    for (std::size_t i = 0; i < p.x.size();) {
        if (time_ - p.birth[i] < p.life[i]) {
            ++i;
            continue;
        }
        for (auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.life, &p.size}) {
            (*v)[i] = v->back();
            v->pop_back();
        }
        p.birth[i] = p.birth.back();
        p.birth.pop_back();
        p.id[i] = p.id.back();
        p.id.pop_back();
    }
    emit(dt);
}

void ParticleSystem::emit(double dt) {
    const EmitterParams& e = params_;
    const double wanted = carry_ + std::max(0.0, (e.rate + reeves() * e.rate_variance) * dt);
    const double n = std::floor(wanted);
    carry_ = wanted - n;
    const glm::dvec3 d = glm::normalize(glm::dvec3(e.direction));
    const glm::dvec3 a = glm::normalize(glm::cross(d, std::abs(d.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0)));
    const glm::dvec3 b = glm::cross(d, a);
    const double cos_spread = std::cos(e.spread);
    for (double k = 0; k < n; ++k) {
        const double speed = e.speed + reeves() * e.speed_variance;
        const double cos_t = 1 - (1 - cos_spread) * uniform();
        const double phi = 2 * 3.14159265358979323846 * uniform();
        const double life = e.lifetime + reeves() * e.lifetime_variance;
        const double size = e.size + reeves() * e.size_variance;
        const std::uint64_t id = born_++;
        if (p_.x.size() >= e.max_particles) continue;
        const double sin_t = std::sqrt(std::max(0.0, 1 - cos_t * cos_t));
        const glm::dvec3 v = speed * (a * (sin_t * std::cos(phi)) + b * (sin_t * std::sin(phi)) + d * cos_t);
        p_.x.push_back(e.position.x);
        p_.y.push_back(e.position.y);
        p_.z.push_back(e.position.z);
        p_.vx.push_back(static_cast<float>(v.x));
        p_.vy.push_back(static_cast<float>(v.y));
        p_.vz.push_back(static_cast<float>(v.z));
        p_.birth.push_back(time_);
        p_.life.push_back(static_cast<float>(life));
        p_.size.push_back(static_cast<float>(size));
        p_.id.push_back(id);
    }
}

glm::vec4 ParticleSystem::color(std::size_t i) const {
    const float t = p_.life[i] > 0 ? std::clamp(static_cast<float>(age(i) / p_.life[i]), 0.0f, 1.0f) : 1.0f;
    return glm::mix(params_.birth_color, params_.death_color, t);
}

}  // namespace vergence::runtime
