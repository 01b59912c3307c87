// Skinning (LBS and DQS), glTF animation sampling and the glTF loader's checks, against
// values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "runtime/dynamic/skinning.h"
#include "runtime/gltf/gltf_model.h"

using namespace vergence;
using namespace vergence::runtime;

namespace {

// A cylinder of radius 1 along x from 0 to 2, rings of 16 vertices at x = 0, 0.25, ..., 2,
// bound to two joints: weights go linearly from joint 0 (x = 0) to joint 1 (x = 2).
SkinData cylinder(int rings = 9, int around = 16) {
    SkinData s;
    s.joints.resize(1);
    s.weights.resize(1);
    for (int r = 0; r < rings; ++r) {
        const float x = 2.0f * static_cast<float>(r) / static_cast<float>(rings - 1), w1 = x / 2.0f;
        for (int a = 0; a < around; ++a) {
            const float th = 2.0f * glm::pi<float>() * static_cast<float>(a) / static_cast<float>(around);
            s.positions.push_back({x, std::cos(th), std::sin(th)});
            s.normals.push_back({0.0f, std::cos(th), std::sin(th)});
            s.joints[0].push_back({0, 1, 0, 0});
            s.weights[0].push_back({1.0f - w1, w1, 0.0f, 0.0f});
        }
    }
    return s;
}

// Mean distance of the middle ring's vertices from the axis: 1 at rest.
double middle_radius(const SkinnedVertices& v, int rings = 9, int around = 16) {
    double sum = 0;
    const int r = rings / 2;
    for (int a = 0; a < around; ++a) {
        const glm::vec3 p = v.positions[static_cast<std::size_t>(r * around + a)];
        sum += std::sqrt(static_cast<double>(p.y * p.y + p.z * p.z));
    }
    return sum / around;
}

}  // namespace

TEST(Skinning, RigidSingleInfluenceVerticesAgreeInLbsAndDqs) {
    SkinData s;
    s.positions = {{1, 2, 3}, {-1, 0, 0.5f}};
    s.normals = {{0, 0, 1}, {1, 0, 0}};
    s.joints = {{{0, 0, 0, 0}, {1, 0, 0, 0}}};
    s.weights = {{{1, 0, 0, 0}, {1, 0, 0, 0}}};
    const glm::mat4 j0 = glm::translate(glm::mat4(1.0f), {0.5f, -1, 2}) * glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(1, 2, 3)));
    const glm::mat4 j1 = glm::rotate(glm::mat4(1.0f), -2.5f, glm::vec3(0, 1, 0));
    const std::vector<glm::mat4> joints{j0, j1};
    SkinnedVertices lbs, dqs;
    skin(s, joints, SkinningMethod::lbs, lbs);
    skin(s, joints, SkinningMethod::dqs, dqs);
    for (std::size_t v = 0; v < 2; ++v) {
        const glm::vec3 want = glm::vec3(joints[v] * glm::vec4(s.positions[v], 1));
        EXPECT_NEAR(glm::distance(lbs.positions[v], want), 0, 1e-5);
        EXPECT_NEAR(glm::distance(dqs.positions[v], want), 0, 1e-5);
        const glm::vec3 n = glm::mat3(joints[v]) * s.normals[v];
        EXPECT_NEAR(glm::distance(lbs.normals[v], n), 0, 1e-5);
        EXPECT_NEAR(glm::distance(dqs.normals[v], n), 0, 1e-5);
    }
}

// The candy-wrapper case: joint 1 twisted 180 degrees about the cylinder's axis. LBS blends
// the two matrices half and half in the middle, and (I + R(180)) / 2 maps y and z to 0: the
// middle ring collapses onto the axis. DQS blends rotations, so the middle ring turns 90
// degrees and keeps its radius.
TEST(Skinning, DqsKeepsTheVolumeOfATwistedCylinderWhereLbsCollapses) {
    const SkinData s = cylinder();
    const std::vector<glm::mat4> joints{glm::mat4(1.0f), glm::rotate(glm::mat4(1.0f), glm::pi<float>() * 0.999f, glm::vec3(1, 0, 0))};
    SkinnedVertices lbs, dqs;
    skin(s, joints, SkinningMethod::lbs, lbs);
    skin(s, joints, SkinningMethod::dqs, dqs);
    const double r_lbs = middle_radius(lbs), r_dqs = middle_radius(dqs);
    // LBS: the blend (I + R) / 2 scales y and z by |cos(theta / 2)| = cos(0.4995 pi).
    EXPECT_NEAR(r_lbs, std::cos(0.4995 * M_PI), 1e-4);
    EXPECT_LT(r_lbs, 0.01);
    EXPECT_NEAR(r_dqs, 1.0, 1e-4);
    std::printf("middle ring radius after a 180 degree twist: LBS %.4f, DQS %.4f (rest 1)\n", r_lbs, r_dqs);
}

TEST(Skinning, JointsWithScaleFallBackToLbs) {
    EXPECT_FALSE(has_scale(glm::rotate(glm::mat4(1.0f), 1.0f, glm::vec3(0, 0, 1))));
    EXPECT_TRUE(has_scale(glm::scale(glm::mat4(1.0f), glm::vec3(2, 1, 1))));
    EXPECT_TRUE(has_scale(glm::scale(glm::mat4(1.0f), glm::vec3(-1, 1, 1))));  // a reflection
    SkinData s = cylinder();
    const std::vector<glm::mat4> joints{glm::mat4(1.0f), glm::scale(glm::mat4(1.0f), glm::vec3(1, 2, 2))};
    SkinnedVertices lbs, dqs;
    skin(s, joints, SkinningMethod::lbs, lbs);
    skin(s, joints, SkinningMethod::dqs, dqs);
    // Every vertex touches joint 1 except the first ring: those go through LBS in both.
    for (std::size_t v = 16; v < s.vertex_count(); ++v) ASSERT_EQ(lbs.positions[v], dqs.positions[v]) << v;
    EXPECT_NEAR(middle_radius(lbs), 1.5, 1e-5);  // half of 1 plus half of 2
}

TEST(GltfSampling, LinearStepCubicAndClamping) {
    GltfSampler s;
    s.times = {1, 2, 4};
    s.values = {{0, 0, 0, 0}, {10, 20, 30, 0}, {30, 20, 10, 0}};
    EXPECT_EQ(sample(s, 0.0, false), glm::dvec4(0));           // before the first key: the first
    EXPECT_EQ(sample(s, 9.0, false), glm::dvec4(30, 20, 10, 0));  // after the last: the last
    const glm::dvec4 v = sample(s, 3.0, false);                // halfway between keys 2 and 4
    EXPECT_NEAR(v.x, 20, 1e-12);
    EXPECT_NEAR(v.y, 20, 1e-12);
    EXPECT_NEAR(v.z, 20, 1e-12);
    s.interpolation = GltfSampler::Interpolation::step;
    EXPECT_EQ(sample(s, 3.9, false), glm::dvec4(10, 20, 30, 0));
    EXPECT_EQ(sample(s, 2.0, false), glm::dvec4(10, 20, 30, 0));
    // Cubic: keys at 0 and 2, values 0 and 1, out-tangent of the first 1, in-tangent of the
    // second 0. At u = 0.5 (t = 1): (2u^3 - 3u^2 + 1) 0 + (u^3 - 2u^2 + u) 2 * 1
    // + (-2u^3 + 3u^2) 1 + (u^3 - u^2) 2 * 0 = 0.125 * 2 + 0.5 = 0.75.
    GltfSampler c;
    c.interpolation = GltfSampler::Interpolation::cubicspline;
    c.times = {0, 2};
    c.values = {{9, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {9, 0, 0, 0}};
    EXPECT_NEAR(sample(c, 1.0, false).x, 0.75, 1e-12);
    EXPECT_EQ(sample(c, -1.0, false).x, 0.0);  // the first key's value, not its tangent
    EXPECT_EQ(sample(c, 5.0, false).x, 1.0);
    // Rotations slerp: halfway from identity to 90 degrees about z is 45 degrees, and keys off
    // unit length (as SimpleSkin's 0.707s) are normalized.
    GltfSampler r;
    r.times = {0, 1};
    r.values = {{0, 0, 0, 1}, {0, 0, 0.707f, 0.707f}};
    const glm::dvec4 q = sample(r, 0.5, true);
    EXPECT_NEAR(q.z, std::sin(M_PI / 8), 1e-6);
    EXPECT_NEAR(q.w, std::cos(M_PI / 8), 1e-6);
}

// ---- malformed glTF ------------------------------------------------------------------

namespace {

std::string base64(const std::vector<std::uint8_t>& b) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < b.size(); i += 3) {
        const std::uint32_t v = static_cast<std::uint32_t>(b[i]) << 16 | (i + 1 < b.size() ? b[i + 1] << 8 : 0) | (i + 2 < b.size() ? b[i + 2] : 0);
        out += k[v >> 18 & 63];
        out += k[v >> 12 & 63];
        out += i + 1 < b.size() ? k[v >> 6 & 63] : '=';
        out += i + 2 < b.size() ? k[v & 63] : '=';
    }
    return out;
}

template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    b.insert(b.end(), raw, raw + sizeof(T));
}

// One skinned triangle: positions (36 bytes), indices (6, padded to 8), joints (3 x 4
// unsigned bytes), weights (3 x 4 floats); one joint node.
struct Tri {
    std::vector<std::uint16_t> indices{0, 1, 2};
    std::uint8_t joint = 0;
    float weight = 1.0f;
    int position_count = 3;
    bool missing_buffer = false;

    std::string json() const {
        std::vector<std::uint8_t> b;
        for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(b, f);
        for (auto i : indices) put(b, i);
        put(b, std::uint16_t{0});
        for (int v = 0; v < 3; ++v) b.insert(b.end(), {joint, 0, 0, 0});
        for (int v = 0; v < 3; ++v)
            for (float f : {weight, 0.f, 0.f, 0.f}) put(b, f);
        const std::string uri = missing_buffer ? "missing.bin" : "data:application/octet-stream;base64," + base64(b);
        return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
          "nodes": [{"mesh": 0, "skin": 0}, {"name": "bone"}],
          "skins": [{"joints": [1]}],
          "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 2, "WEIGHTS_0": 3}, "indices": 1}]}],
          "buffers": [{"uri": ")" + uri + R"(", "byteLength": 104}],
          "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6},
                          {"buffer": 0, "byteOffset": 44, "byteLength": 12}, {"buffer": 0, "byteOffset": 56, "byteLength": 48}],
          "accessors": [{"bufferView": 0, "componentType": 5126, "count": )" + std::to_string(position_count) +
               R"(, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                        {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
                        {"bufferView": 2, "componentType": 5121, "count": 3, "type": "VEC4"},
                        {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"}]})";
    }
    Result<GltfModel> load() const {
        const std::string j = json();
        return GltfModel::load_from_memory({reinterpret_cast<const std::uint8_t*>(j.data()), j.size()}, "/nonexistent", "tri.gltf");
    }
};

}  // namespace

TEST(GltfLoad, AWellFormedTriangleLoadsAndSkins) {
    auto m = Tri{}.load();
    ASSERT_TRUE(m) << m.error().message;
    ASSERT_EQ(m->meshes.size(), 1u);
    EXPECT_EQ(m->meshes[0].primitives[0].indices, (std::vector<std::uint32_t>{0, 1, 2}));
    const auto posed = m->pose_skinned(-1, 0, SkinningMethod::lbs);
    ASSERT_EQ(posed.size(), 1u);
    EXPECT_EQ(posed[0].name, "tri");
    EXPECT_EQ(posed[0].vertices.positions[1], glm::vec3(1, 0, 0));
}

TEST(GltfLoad, MalformedFilesAreClearErrors) {
    Tri bad_index;
    bad_index.indices = {0, 1, 5};
    auto a = bad_index.load();
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().message, "tri.gltf: mesh 0 (tri) primitive 0 indices (accessor 1) element 2 is 5, past the 3 vertices");

    Tri past;
    past.position_count = 4;  // 48 bytes from a 36-byte view
    auto b = past.load();
    ASSERT_FALSE(b);
    EXPECT_NE(b.error().message.find("accessor 0 (mesh 0 (tri) primitive 0 POSITION) runs past the end of its buffer view"),
              std::string::npos)
        << b.error().message;

    Tri joint;
    joint.joint = 3;  // the skin has one joint
    auto c = joint.load();
    ASSERT_FALSE(c);
    EXPECT_NE(c.error().message.find("names joint 3 of skin 0, which has 1"), std::string::npos) << c.error().message;

    Tri nan;
    nan.weight = std::nanf("");
    auto d = nan.load();
    ASSERT_FALSE(d);
    EXPECT_NE(d.error().message.find("WEIGHTS_0) holds NaN"), std::string::npos) << d.error().message;

    Tri missing;
    missing.missing_buffer = true;
    auto e = missing.load();
    ASSERT_FALSE(e);
    EXPECT_EQ(e.error().message.rfind("tri.gltf: ", 0), 0u);
    EXPECT_NE(e.error().message.find("missing.bin"), std::string::npos) << e.error().message;

    const std::string junk = "{\"asset\": ";
    auto f = GltfModel::load_from_memory({reinterpret_cast<const std::uint8_t*>(junk.data()), junk.size()}, "", "junk.gltf");
    ASSERT_FALSE(f);
    EXPECT_EQ(f.error().message.rfind("junk.gltf: not a glTF file tinygltf can read", 0), 0u) << f.error().message;
}
