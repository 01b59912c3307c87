// Skinning (LBS and DQS), glTF animation sampling and the glTF loader's checks, against
// values worked out by hand.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "runtime/dynamic/skinning.h"
#include "runtime/gltf/gltf_model.h"
#include "runtime/gltf/gltf_scene.h"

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
    const glm::mat4 j0 = glm::translate(glm::mat4(1.0f), {0.5f, -1, 2}) *
                         glm::rotate(glm::mat4(1.0f), 0.7f, glm::normalize(glm::vec3(1, 2, 3)));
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
    const std::vector<glm::mat4> joints{glm::mat4(1.0f),
                                        glm::rotate(glm::mat4(1.0f), glm::pi<float>() * 0.999f, glm::vec3(1, 0, 0))};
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

// ---- three and four influences, against blends worked out by hand ---------------------

namespace {

// p = (1, 0, 0) and its normal (0, 0, 1), moved by four joints:
//   J0 = translate(1, 0, 0):                      p -> (2, 0, 0)
//   J1 = translate(0, 2, 0):                      p -> (1, 2, 0)
//   J2 = rotate 90 degrees about z:               p -> (0, 1, 0)
//   J3 = translate(0, 0, 3) * rotate 90 about y:  p -> (0, 0, -1) + (0, 0, 3) = (0, 0, 2)
std::vector<glm::mat4> four_joints() {
    const float quarter = glm::half_pi<float>();
    return {glm::translate(glm::mat4(1.0f), {1, 0, 0}), glm::translate(glm::mat4(1.0f), {0, 2, 0}),
            glm::rotate(glm::mat4(1.0f), quarter, glm::vec3(0, 0, 1)),
            glm::translate(glm::mat4(1.0f), {0, 0, 3}) * glm::rotate(glm::mat4(1.0f), quarter, glm::vec3(0, 1, 0))};
}

// One vertex with weights w over joints 0..3, in one set of four or spread over two sets
// (the second set naming the joints in reverse order), which skin() takes by another path.
SkinData one_vertex(glm::vec4 w, bool two_sets) {
    SkinData s;
    s.positions = {{1, 0, 0}};
    s.normals = {{0, 0, 1}};
    if (!two_sets) {
        s.joints = {{{0, 1, 2, 3}}};
        s.weights = {{w}};
    } else {
        s.joints = {{{0, 1, 2, 3}}, {{3, 2, 1, 0}}};
        s.weights = {{w * 0.5f}, {glm::vec4(w.w, w.z, w.y, w.x) * 0.5f}};
    }
    return s;
}

void expect_near(glm::vec3 got, glm::dvec3 want, double tol) {
    EXPECT_NEAR(got.x, want.x, tol);
    EXPECT_NEAR(got.y, want.y, tol);
    EXPECT_NEAR(got.z, want.z, tol);
}

}  // namespace

// LBS: p' = sum of w_i J_i p. With w = (0.1, 0.2, 0.3, 0.4):
//   0.1 (2, 0, 0) + 0.2 (1, 2, 0) + 0.3 (0, 1, 0) + 0.4 (0, 0, 2) = (0.4, 0.7, 0.8).
// The normal goes through the blended 3x3 part M = 0.3 I + 0.3 Rz + 0.4 Ry (J0 and J1 are
// pure translations), whose columns are c0 = (0.3, 0.3, -0.4), c1 = (-0.3, 0.7, 0),
// c2 = (0.4, 0, 0.6). The inverse transpose times (0, 0, 1) is along c0 x c1 =
// (0.3*0 - (-0.4)*0.7, (-0.4)*(-0.3) - 0.3*0, 0.3*0.7 - 0.3*(-0.3)) = (0.28, 0.12, 0.30).
TEST(Skinning, LbsBlendsFourInfluences) {
    const auto joints = four_joints();
    const glm::dvec3 n = glm::normalize(glm::dvec3(0.28, 0.12, 0.30));
    for (bool two_sets : {false, true}) {
        SCOPED_TRACE(two_sets ? "two sets" : "one set");
        const SkinData s = one_vertex({0.1f, 0.2f, 0.3f, 0.4f}, two_sets);
        SkinnedVertices out;
        skin(s, joints, SkinningMethod::lbs, out);
        expect_near(out.positions[0], {0.4, 0.7, 0.8}, 1e-6);
        expect_near(out.normals[0], n, 1e-6);
        expect_near(skin_position_lbs(s, 0, joints), {0.4, 0.7, 0.8}, 1e-6);
    }
}

// Three non-zero influences, the fourth slot naming joint 3 with weight 0 (it must add
// nothing): 0.5 (2, 0, 0) + 0.3 (1, 2, 0) + 0.2 (0, 1, 0) = (1.3, 0.8, 0). M = 0.8 I + 0.2 Rz
// has columns (0.8, 0.2, 0), (-0.2, 0.8, 0), (0, 0, 1): the normal stays (0, 0, 1).
TEST(Skinning, LbsBlendsThreeInfluencesAndIgnoresAZeroWeight) {
    const auto joints = four_joints();
    for (bool two_sets : {false, true}) {
        SCOPED_TRACE(two_sets ? "two sets" : "one set");
        SkinnedVertices out;
        skin(one_vertex({0.5f, 0.3f, 0.2f, 0.0f}, two_sets), joints, SkinningMethod::lbs, out);
        expect_near(out.positions[0], {1.3, 0.8, 0.0}, 1e-6);
        expect_near(out.normals[0], {0, 0, 1}, 1e-6);
    }
}

namespace {

// Joints turning about z by a = 0, 60, 120 and 150 degrees, each then lifted 5 along z: unit
// quaternions (0, 0, sin(a/2), cos(a/2)), all within 90 degrees of the first (a turn of 180
// would be as near the first's negative: no sign to align by).
constexpr std::array<double, 4> kTurns_deg = {0, 60, 120, 150};

std::vector<glm::mat4> turning_joints() {
    std::vector<glm::mat4> out;
    for (double deg : kTurns_deg)
        out.push_back(glm::translate(glm::mat4(1.0f), {0, 0, 5}) *
                      glm::rotate(glm::mat4(1.0f), static_cast<float>(glm::radians(deg)), glm::vec3(0, 0, 1)));
    return out;
}

// Kavan et al.'s blend of rotations about one axis: the real parts sum to (0, 0, S, C) with
// C = sum w_i cos(a_i / 2), S = sum w_i sin(a_i / 2) (all on the first's side: no sign
// flips), which normalizes to a turn by phi with cos phi = (C^2 - S^2) / (C^2 + S^2) and
// sin phi = 2 C S / (C^2 + S^2). The lift along the axis commutes with the turns, so the dual
// parts blend to the same lift: p = (1, 0, 0) goes to (cos phi, sin phi, 5).
glm::dvec3 turned(const std::array<double, 4>& w) {
    double c = 0, s = 0;
    for (std::size_t i = 0; i < 4; ++i) {
        c += w[i] * std::cos(glm::radians(kTurns_deg[i]) / 2);
        s += w[i] * std::sin(glm::radians(kTurns_deg[i]) / 2);
    }
    const double k = c * c + s * s;
    return {(c * c - s * s) / k, 2 * c * s / k, 5.0};
}

}  // namespace

// w = (0.1, 0.2, 0.3, 0.4): C = 0.1 + 0.2 cos 30 + 0.3 cos 60 + 0.4 cos 75 = 0.5267,
// S = 0.2 sin 30 + 0.3 sin 60 + 0.4 sin 75 = 0.7462: a turn by 109.6 degrees.
TEST(Skinning, DqsBlendsFourInfluences) {
    const auto joints = turning_joints();
    const glm::dvec3 want = turned({0.1, 0.2, 0.3, 0.4});
    for (bool two_sets : {false, true}) {
        SCOPED_TRACE(two_sets ? "two sets" : "one set");
        SkinData s = one_vertex({0.1f, 0.2f, 0.3f, 0.4f}, two_sets);
        s.normals = {{1, 0, 0}};  // turned by phi, not lifted: (cos phi, sin phi, 0)
        SkinnedVertices out;
        skin(s, joints, SkinningMethod::dqs, out);
        expect_near(out.positions[0], want, 1e-5);
        expect_near(out.normals[0], {want.x, want.y, 0.0}, 1e-5);
    }
}

// w = (0.5, 0.3, 0.2, 0) with the fourth slot naming the 150-degree joint. And translations
// alone blend as LBS does: four joints lifting (1, 0, 0), (0, 2, 0), (0, 0, 4), (8, 0, 0) with
// w = (0.1, 0.2, 0.3, 0.4) move p by (0.1 + 3.2, 0.4, 1.2).
TEST(Skinning, DqsBlendsThreeInfluencesAndTranslations) {
    for (bool two_sets : {false, true}) {
        SCOPED_TRACE(two_sets ? "two sets" : "one set");
        SkinnedVertices out;
        skin(one_vertex({0.5f, 0.3f, 0.2f, 0.0f}, two_sets), turning_joints(), SkinningMethod::dqs, out);
        expect_near(out.positions[0], turned({0.5, 0.3, 0.2, 0.0}), 1e-5);
        const std::vector<glm::mat4> lifts{
            glm::translate(glm::mat4(1.0f), {1, 0, 0}), glm::translate(glm::mat4(1.0f), {0, 2, 0}),
            glm::translate(glm::mat4(1.0f), {0, 0, 4}), glm::translate(glm::mat4(1.0f), {8, 0, 0})};
        skin(one_vertex({0.1f, 0.2f, 0.3f, 0.4f}, two_sets), lifts, SkinningMethod::dqs, out);
        expect_near(out.positions[0], {1.0 + 3.3, 0.4, 1.2}, 1e-5);
    }
}

TEST(GltfSampling, LinearStepCubicAndClamping) {
    GltfSampler s;
    s.times = {1, 2, 4};
    s.values = {{0, 0, 0, 0}, {10, 20, 30, 0}, {30, 20, 10, 0}};
    EXPECT_EQ(sample(s, 0.0, false), glm::dvec4(0));  // before the first key: the first
    EXPECT_EQ(sample(s, 9.0, false), glm::dvec4(30, 20, 10, 0));  // after the last: the last
    const glm::dvec4 v = sample(s, 3.0, false);  // halfway between keys 2 and 4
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
        const std::uint32_t v = static_cast<std::uint32_t>(b[i]) << 16 | (i + 1 < b.size() ? b[i + 1] << 8 : 0) |
                                (i + 2 < b.size() ? b[i + 2] : 0);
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
          "buffers": [{"uri": ")" +
               uri + R"(", "byteLength": 104}],
          "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6},
                          {"buffer": 0, "byteOffset": 44, "byteLength": 12}, {"buffer": 0, "byteOffset": 56, "byteLength": 48}],
          "accessors": [{"bufferView": 0, "componentType": 5126, "count": )" +
               std::to_string(position_count) +
               R"(, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                        {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
                        {"bufferView": 2, "componentType": 5121, "count": 3, "type": "VEC4"},
                        {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC4"}]})";
    }
    Result<GltfModel> load() const {
        const std::string j = json();
        return GltfModel::load_from_memory({reinterpret_cast<const std::uint8_t*>(j.data()), j.size()}, "/nonexistent",
                                           "tri.gltf");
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
    EXPECT_EQ(a.error().message,
              "tri.gltf: mesh 0 (tri) primitive 0 indices (accessor 1) element 2 is 5, past the 3 vertices");

    Tri past;
    past.position_count = 4;  // 48 bytes from a 36-byte view
    auto b = past.load();
    ASSERT_FALSE(b);
    EXPECT_NE(
        b.error().message.find("accessor 0 (mesh 0 (tri) primitive 0 POSITION) runs past the end of its buffer view"),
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
    auto f =
        GltfModel::load_from_memory({reinterpret_cast<const std::uint8_t*>(junk.data()), junk.size()}, "", "junk.gltf");
    ASSERT_FALSE(f);
    EXPECT_EQ(f.error().message.rfind("junk.gltf: not a glTF file tinygltf can read", 0), 0u) << f.error().message;
}

// ---- what the loader checks before and after tinygltf reads a file -------------------

namespace {

using Json = nlohmann::json;

Result<GltfModel> load_text(const std::string& text, const std::string& origin = "tri.gltf") {
    return GltfModel::load_from_memory({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()},
                                       "/nonexistent", origin);
}

// The triangle's JSON with `edit` applied, loaded.
Result<GltfModel> load_edited(const std::function<void(Json&)>& edit) {
    Json j = Json::parse(Tri{}.json());
    edit(j);
    return load_text(j.dump());
}

std::string error_of(const std::function<void(Json&)>& edit) {
    const auto m = load_edited(edit);
    return m ? std::string("(loaded)") : m.error().message;
}

// Appends a buffer holding `bytes` (as a data URI), a view of it and an accessor over it;
// returns the accessor's index.
int add_accessor(Json& j, const std::vector<std::uint8_t>& bytes, int component_type, const std::string& type,
                 int count) {
    j["buffers"].push_back(
        {{"uri", "data:application/octet-stream;base64," + base64(bytes)}, {"byteLength", bytes.size()}});
    j["bufferViews"].push_back({{"buffer", j["buffers"].size() - 1}, {"byteLength", bytes.size()}});
    j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1},
                              {"componentType", component_type},
                              {"type", type},
                              {"count", count}});
    return static_cast<int>(j["accessors"].size()) - 1;
}

int add_floats(Json& j, const std::vector<float>& values, const std::string& type, int components) {
    std::vector<std::uint8_t> b;
    for (float f : values) put(b, f);
    return add_accessor(j, b, 5126, type, static_cast<int>(values.size()) / components);
}

// An animation of node 1 (the bone) along `path`, keys at `times` with `values`.
void animate(Json& j, const std::vector<float>& times, const std::vector<float>& values, const std::string& path,
             int components) {
    const int in = add_floats(j, times, "SCALAR", 1);
    const int out = add_floats(j, values, components == 4 ? "VEC4" : components == 3 ? "VEC3" : "SCALAR", components);
    j["animations"] =
        Json::array({{{"samplers", Json::array({{{"input", in}, {"output", out}}})},
                      {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", path}}}}})}}});
}

}  // namespace

// A file nested 30,000 arrays deep crashed tinygltf's recursive parse (a stack overflow).
// The nesting is measured first: the 256th array inside the outer object opens level 257.
TEST(GltfLoad, DeepNestingIsRefusedBeforeTheParse) {
    const std::string prefix = R"({"asset":{"version":"2.0"},"extras":)";
    auto nested = [&](int depth) {
        return prefix + std::string(static_cast<std::size_t>(depth), '[') +
               std::string(static_cast<std::size_t>(depth), ']') + "}";
    };
    auto deep = load_text(nested(30000), "deep.gltf");
    ASSERT_FALSE(deep);
    EXPECT_EQ(deep.error().message,
              "deep.gltf:1:" + std::to_string(prefix.size() + 256) + ": JSON nested deeper than 256 levels");
    EXPECT_TRUE(load_text(nested(255), "deep.gltf")) << "256 levels in all are allowed";
    // The same inside a .glb: its JSON chunk (glTF 2.0 section 4.4: 12-byte header, then the
    // chunk's length, its type "JSON", its bytes padded to 4 with spaces).
    std::string json = nested(30000);
    json.resize((json.size() + 3) / 4 * 4, ' ');
    std::vector<std::uint8_t> glb{'g', 'l', 'T', 'F'};
    put(glb, std::uint32_t{2});
    put(glb, static_cast<std::uint32_t>(20 + json.size()));
    put(glb, static_cast<std::uint32_t>(json.size()));
    put(glb, std::uint32_t{0x4E4F534A});
    glb.insert(glb.end(), json.begin(), json.end());
    auto binary = GltfModel::load_from_memory(glb, "/nonexistent", "deep.glb");
    ASSERT_FALSE(binary);
    EXPECT_EQ(binary.error().message, "deep.glb (JSON chunk):1:" + std::to_string(prefix.size() + 256) +
                                          ": JSON nested deeper than 256 levels");
}

// tinygltf replaced each of these with its default and loaded another model (a byteOffset
// of -4 read from 0); the glTF schema's rules make them errors.
TEST(GltfLoad, IndicesAndCountsOutsideTheSchemaAreErrors) {
    const std::string index = "is not an index (a whole number from 0 to 2147483647)";
    EXPECT_EQ(error_of([](Json& j) { j["bufferViews"][0]["byteOffset"] = -4; }),
              "tri.gltf: bufferView 0: byteOffset -4 is not a whole number from 0");
    EXPECT_EQ(error_of([](Json& j) { j["bufferViews"][0]["byteOffset"] = 4.0; }),
              "tri.gltf: bufferView 0: byteOffset 4.0 is not a whole number from 0");
    EXPECT_EQ(error_of([](Json& j) { j["bufferViews"][2]["byteStride"] = 6; }),
              "tri.gltf: bufferView 2: byteStride 6 is not a multiple of 4 from 4 to 252");
    EXPECT_EQ(error_of([](Json& j) { j["bufferViews"][0]["byteLength"] = 0; }),
              "tri.gltf: bufferView 0: byteLength 0 is not a whole number from 1");
    EXPECT_EQ(error_of([](Json& j) { j["accessors"][0]["byteOffset"] = -12; }),
              "tri.gltf: accessor 0: byteOffset -12 is not a whole number from 0");
    EXPECT_EQ(error_of([](Json& j) { j["accessors"][0]["count"] = 0; }),
              "tri.gltf: accessor 0: count 0 is not a whole number from 1");
    EXPECT_EQ(error_of([](Json& j) { j["accessors"][1]["bufferView"] = -1; }),
              "tri.gltf: accessor 1: bufferView -1 " + index);
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][0]["mesh"] = 1.5; }), "tri.gltf: node 0: mesh 1.5 " + index);
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][0]["mesh"] = 4294967296; }),
              "tri.gltf: node 0: mesh 4294967296 " + index);
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][0]["skin"] = "0"; }), "tri.gltf: node 0: skin \"0\" " + index);
    EXPECT_EQ(error_of([](Json& j) { j["skins"][0]["joints"] = {-1}; }),
              "tri.gltf: skin 0: joints element 0 -1 " + index);
    EXPECT_EQ(error_of([](Json& j) {
                  j["scenes"][0]["nodes"] = {0, 1.0};
              }),
              "tri.gltf: scene 0: nodes element 1 1.0 " + index);
    EXPECT_EQ(error_of([](Json& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = -3; }),
              "tri.gltf: mesh 0 primitive 0: attributes POSITION -3 " + index);
    EXPECT_EQ(error_of([](Json& j) { j["meshes"][0]["primitives"][0]["mode"] = 9; }),
              "tri.gltf: mesh 0 primitive 0: mode 9 is not a primitive mode from 0 to 6");
    EXPECT_EQ(error_of([](Json& j) {
                  j["nodes"][1]["translation"] = {1, "x", 3};
              }),
              "tri.gltf: node 1: translation [1,\"x\",3] is not 3 numbers");
    EXPECT_EQ(error_of([](Json& j) {
                  j["nodes"][1]["scale"] = {1, 1};
              }),
              "tri.gltf: node 1: scale [1,1] is not 3 numbers");
    EXPECT_EQ(error_of([](Json& j) {
                  j["nodes"][1]["rotation"] = {2, 0, 0, 0};
              }),
              "tri.gltf: node 1: rotation [2,0,0,0] is not 4 numbers from -1 to 1 (a unit quaternion x, y, z, w)");
    EXPECT_EQ(error_of([](Json& j) {
                  j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {2, 0, 0, 1}}}}}};
              }),
              "tri.gltf: material 0 pbrMetallicRoughness: baseColorFactor [2,0,0,1] is not 4 numbers from 0 to 1");
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][1] = 7; }), "tri.gltf: node 1: is not a JSON object");
    // The values the schema allows still load.
    EXPECT_EQ(error_of([](Json& j) {
                  j["bufferViews"][0]["byteOffset"] = 0;
                  j["nodes"][1]["translation"] = {1, 2, 3};
                  j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0.5, 0, 1}}}}}};
              }),
              "(loaded)");
}

// glTF 2.0 section 5.25: a rotation is a unit quaternion (glTF-Validator allows 0.00769 off),
// a matrix is decomposable to TRS (its last row 0 0 0 1); every number fits a 32-bit float.
TEST(GltfLoad, NodeTransformsAreCheckedWhereRead) {
    EXPECT_EQ(error_of([](Json& j) {
                  j["nodes"][1]["rotation"] = {0, 0, 0, 0};
              }),
              "tri.gltf: node 1 (bone) has rotation (0, 0, 0, 0) of length 0.000000; a rotation is a unit quaternion "
              "(x, y, z, w)");
    EXPECT_EQ(error_of([](Json& j) {
                  j["nodes"][1]["rotation"] = {0.5, 0, 0, 0};
              }),
              "tri.gltf: node 1 (bone) has rotation (0.5, 0, 0, 0) of length 0.500000; a rotation is a unit quaternion "
              "(x, y, z, w)");
    EXPECT_EQ(error_of([](Json& j) {
                  j["nodes"][1]["translation"] = {1e39, 0, 0};
              }),
              "tri.gltf: node 1 (bone) has translation (1e+39, 0, 0), which is not finite in 32-bit floats");
    EXPECT_EQ(
        error_of([](Json& j) { j["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2}; }),
        "tri.gltf: node 1 (bone) has a matrix whose last row is (0, 0, 0, 2), not (0, 0, 0, 1): a node's matrix is a "
        "translation, rotation and scale");
    // Off unit length by less than the tolerance: loaded, normalized.
    auto m = load_edited([](Json& j) { j["nodes"][1]["rotation"] = {0, 0, 0.003, 0.999}; });  // length 0.999005
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_NEAR(glm::length(m->nodes[1].rotation), 1.0, 1e-12);
    // A scale of 0 is a transform too.
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][1]["scale"] = {0, 0, 0}; }), "(loaded)");
}

// glTF 2.0 section 3.5.3: nodes form disjoint strict trees; a scene lists their roots.
TEST(GltfLoad, TheNodeHierarchyIsAForest) {
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][1]["children"] = {1}; }),
              "tri.gltf: node 1 (bone) is its own child (glTF nodes form trees: no node is its own descendant)");
    EXPECT_EQ(
        error_of([](Json& j) {
            j["nodes"][1]["children"] = {2};
            j["nodes"].push_back({{"children", {3}}});
            j["nodes"].push_back({{"children", {1}}});
            j["scenes"][0]["nodes"] = {0};
        }),
        "tri.gltf: node 1 (bone) is its own descendant (a cycle of children: 1 -> 2 -> 3 -> 1); glTF nodes form trees");
    EXPECT_EQ(error_of([](Json& j) {
                  j["nodes"][0]["children"] = {1};
                  j["nodes"].push_back({{"children", {1}}});
              }),
              "tri.gltf: node 1 (bone) has two parents, node 0 and node 2 (glTF nodes form disjoint trees: a node has "
              "one parent at "
              "most)");
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][0]["children"] = {1, 1}; }), "tri.gltf: node 0 lists child 1 twice");
    EXPECT_EQ(error_of([](Json& j) { j["nodes"][0]["children"] = {1}; }),
              "tri.gltf: scene 0 lists node 1, a child of node 0 (a scene lists the roots of its trees)");
    EXPECT_EQ(error_of([](Json& j) { j["scenes"][0]["nodes"] = {0, 1, 0}; }), "tri.gltf: scene 0 lists node 0 twice");
    EXPECT_EQ(error_of([](Json& j) { j["scene"] = 3; }),
              "tri.gltf: the default scene 3 does not exist (the file has 1)");
    // A chain of n nodes below node 1: the last lies n levels below its root.
    auto chain = [](int n) {
        return [n](Json& j) {
            for (int k = 0; k < n; ++k) {
                j["nodes"][static_cast<std::size_t>(k == 0 ? 1 : k + 1)]["children"] = {k + 2};
                j["nodes"].push_back(Json::object());
            }
        };
    };
    EXPECT_EQ(error_of(chain(1023)), "(loaded)");
    EXPECT_EQ(error_of(chain(1024)),
              "tri.gltf: node 1025 lies 1024 levels below its root; Vergence reads hierarchies up to 1023 levels deep");
}

// glTF 2.0 section 3.11: key times from 0, strictly increasing; an output value per key of
// the path's size; rotations unit quaternions.
TEST(GltfLoad, AnimationKeysAreCheckedWhereRead) {
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, 1, 2}, {0, 0, 0, 1, 0, 0, 2, 0, 0}, "translation", 3);
              }),
              "(loaded)");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, 1, 0.5f}, {0, 0, 0, 1, 0, 0, 2, 0, 0}, "translation", 3);
              }),
              "tri.gltf: animation 0 sampler 0 key times do not increase: key 2 at 0.500000 s after 1.000000 s");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, 1, 1}, {0, 0, 0, 1, 0, 0, 2, 0, 0}, "translation", 3);
              }),
              "tri.gltf: animation 0 sampler 0 key times do not increase: key 2 at 1.000000 s after 1.000000 s");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {-1, 0}, {0, 0, 0, 1, 0, 0}, "translation", 3);
              }),
              "tri.gltf: animation 0 sampler 0 key 0 is at -1.000000 s; key times start at 0 or later");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, std::nanf("")}, {0, 0, 0, 1, 0, 0}, "translation", 3);
              }),
              "tri.gltf: accessor 4 (animation 0 sampler 0 input) holds NaN or infinity (element 1)");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, 1}, {0, 0, 0, std::numeric_limits<float>::infinity(), 0, 0}, "translation", 3);
              }),
              "tri.gltf: accessor 5 (animation 0 sampler 0 output) holds NaN or infinity (element 1)");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, 1}, {0, 0, 0, 1, 0, 0, 0, 1}, "translation", 4);
              }),
              "tri.gltf: animation 0 channel 0 (translation, sampler 0): output values have 4 components, expected 3");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, 1}, {0, 0, 0, 1, 0, 0, 0, 0}, "rotation", 4);
              }),
              "tri.gltf: animation 0 channel 0 (rotation, sampler 0): key 1 rotation has length 0.000000; a rotation "
              "is a unit quaternion");
    EXPECT_EQ(error_of([](Json& j) {
                  animate(j, {0, 1}, {0, 0, 0}, "translation", 3);
              }),
              "tri.gltf: animation 0 channel 0 (translation, sampler 0): 1 output values for 2 keys");
    // A channel without a node targets what an extension says (section 5.6): not animated.
    auto m = load_edited([](Json& j) {
        animate(j, {0, 1}, {0, 0, 0, 1, 0, 0}, "translation", 3);
        j["animations"][0]["channels"][0]["target"].erase("node");
    });
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_TRUE(m->animations.at(0).channels.empty());
}

// glTF 2.0 section 3.6.2.3: a sparse accessor's strictly increasing indices name the
// elements its values replace. The triangle's third vertex (0, 1, 0) becomes (5, 6, 7).
TEST(GltfLoad, SparseAccessorsReplaceTheElementsTheyName) {
    auto sparse = [](std::vector<std::uint16_t> indices, std::vector<float> values) {
        return [indices, values](Json& j) {
            std::vector<std::uint8_t> b;
            for (auto i : indices) put(b, i);
            const int idx = add_accessor(j, b, 5123, "SCALAR", static_cast<int>(indices.size()));
            const int val = add_floats(j, values, "VEC3", 3);
            j["accessors"][0]["sparse"] = {
                {"count", indices.size()},
                {"indices",
                 {{"bufferView", j["accessors"][static_cast<std::size_t>(idx)]["bufferView"]},
                  {"componentType", 5123}}},
                {"values", {{"bufferView", j["accessors"][static_cast<std::size_t>(val)]["bufferView"]}}}};
        };
    };
    auto m = load_edited(sparse({2}, {5, 6, 7}));
    ASSERT_TRUE(m) << m.error().message;
    const auto& p = m->meshes[0].primitives[0].skin.positions;
    EXPECT_EQ(p[0], glm::vec3(0, 0, 0));
    EXPECT_EQ(p[1], glm::vec3(1, 0, 0));
    EXPECT_EQ(p[2], glm::vec3(5, 6, 7));
    EXPECT_EQ(
        error_of(sparse({3}, {5, 6, 7})),
        "tri.gltf: accessor 0 (mesh 0 (tri) primitive 0 POSITION) sparse index 0 is 3, past the accessor's 3 elements");
    EXPECT_EQ(error_of(sparse({2, 1}, {5, 6, 7, 8, 9, 10})),
              "tri.gltf: accessor 0 (mesh 0 (tri) primitive 0 POSITION) sparse indices do not increase: index 1 is 1 "
              "after 2");
    EXPECT_EQ(
        error_of(sparse({0, 1, 2, 2}, std::vector<float>(12, 1.0f))),
        "tri.gltf: accessor 0 (mesh 0 (tri) primitive 0 POSITION) sparse count 4 is not from 1 to the accessor's 3");
    EXPECT_EQ(error_of([&](Json& j) {
                  sparse({2}, {5, 6, 7})(j);
                  j["accessors"][0]["sparse"]["indices"]["byteOffset"] = -2;
              }),
              "tri.gltf: accessor 0 sparse indices: byteOffset -2 is not a whole number from 0");
    EXPECT_EQ(error_of([&](Json& j) {
                  sparse({2}, {5, 6, 7})(j);
                  j["accessors"][0]["sparse"]["values"]["bufferView"] = 99;
              }),
              "tri.gltf: accessor 0 (mesh 0 (tri) primitive 0 POSITION) sparse values names buffer view 99, which does "
              "not exist");
}

// Section 3.6.2.1: without a buffer view an accessor's elements are zeros. Nothing in the
// file bounds their count, so a file of a few hundred bytes could ask for gigabytes: at most
// 2^24 values (5,592,405 VEC3 elements) are read that way.
TEST(GltfLoad, AnAccessorWithoutABufferViewIsZerosUpToABound) {
    auto m = load_edited([](Json& j) { j["accessors"][0].erase("bufferView"); });
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->meshes[0].primitives[0].skin.positions, std::vector<glm::vec3>(3, glm::vec3(0.0f)));
    EXPECT_EQ(error_of([](Json& j) {
                  j["accessors"][0].erase("bufferView");
                  j["accessors"][0]["count"] = 5592406;
              }),
              "tri.gltf: accessor 0 (mesh 0 (tri) primitive 0 POSITION) has no buffer view and claims 5592406 "
              "elements; Vergence reads up "
              "to 16777216 values from none");
}

TEST(GltfLoad, InverseBindMatricesAndTexturesAreChecked) {
    EXPECT_EQ(error_of([](Json& j) {
                  std::vector<float> m(16, 0.0f);
                  m[0] = m[5] = m[10] = m[15] = 1;
                  m[12] = std::nanf("");
                  j["skins"][0]["inverseBindMatrices"] = add_floats(j, m, "MAT4", 16);
              }),
              "tri.gltf: accessor 4 (skin 0 inverseBindMatrices) holds NaN or infinity (element 0)");
    EXPECT_EQ(error_of([](Json& j) {
                  j["textures"] = {{{"source", 3}}};
                  j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
              }),
              "tri.gltf: texture 0 names image 3, which does not exist");
}

TEST(GltfSampling, NanAndTimesJustBeforeTheLastKey) {
    GltfSampler s;
    s.times = {0, 1};
    s.values = {{0, 0, 0, 0}, {10, 0, 0, 0}};
    EXPECT_EQ(sample(s, std::nan(""), false).x, 0.0);  // the first key, never past the keys
    // Rounded to float, t is the last key; in double it lies before it, between keys 0 and 1.
    const double t = std::nextafter(1.0, 0.0);
    ASSERT_EQ(static_cast<float>(t), 1.0f);
    EXPECT_NEAR(sample(s, t, false).x, 10.0, 1e-9);
}

// A parent scaled by 0 has no inverse: each node's transform holds its local matrix, so its
// children's world matrices are 0 (drawn as a point), not NaN.
TEST(GltfAnimator, AZeroScaleParentLeavesItsChildrenFinite) {
    auto m = load_edited([](Json& j) {
        j["nodes"] = {{{"scale", {0, 0, 0}}, {"children", {1}}}, {{"mesh", 0}, {"translation", {1, 2, 3}}}};
        j["scenes"][0]["nodes"] = {0};
        j.erase("skins");
    });
    ASSERT_TRUE(m) << m.error().message;
    Scene scene;
    GltfAnimator::add(scene, scene.root(), std::make_shared<const GltfModel>(std::move(*m)), {});
    std::vector<DrawItem> items;
    scene.collect(items);
    ASSERT_EQ(items.size(), 1u);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_TRUE(std::isfinite(items[0].world[c][r])) << c << "," << r;
}
