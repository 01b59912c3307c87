#include "runtime/gltf/gltf_model.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "base/input_file.h"
#include "base/json_nesting.h"
#include "runtime/gltf/gltf_json_check.h"

namespace vergence::runtime {
namespace {

namespace tg = tinygltf;

// An accessor's elements as doubles, n components each, with every index and range checked.
struct Accessor {
    std::vector<double> values;
    int components = 0;
    std::size_t count = 0;
    double at(std::size_t i, int c) const {
        return values[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)];
    }
};

class Reader {
public:
    Reader(const tg::Model& m, std::string origin) : m_(m), origin_(std::move(origin)) {}

    Error error(const std::string& what) const { return Error{origin_ + ": " + what}; }

    Result<Accessor> read(int index, const std::string& what) const {
        const std::string name = "accessor " + std::to_string(index) + " (" + what + ")";
        if (index < 0 || static_cast<std::size_t>(index) >= m_.accessors.size())
            return error(what + " names accessor " + std::to_string(index) + ", which does not exist");
        const tg::Accessor& a = m_.accessors[static_cast<std::size_t>(index)];
        Accessor out;
        out.components = tg::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
        if (out.components <= 0) return error(name + " has an unknown type");
        out.count = a.count;
        if (a.count > (1u << 26)) return error(name + " claims " + std::to_string(a.count) + " elements");
        if (a.bufferView >= 0) {
            if (Status s =
                    elements({a.bufferView, a.byteOffset, a.count, a.componentType, out.components, a.normalized, true},
                             name, out.values);
                !s)
                return s.error();
        } else {
            // Without a buffer view the elements are zeros (glTF 2.0 section 3.6.2.1), which a
            // sparse accessor then overrides; nothing in the file bounds how many.
            if (a.count * static_cast<std::size_t>(out.components) > kMaxViewlessValues)
                return error(name + " has no buffer view and claims " + std::to_string(a.count) +
                             " elements; Vergence reads up to " + std::to_string(kMaxViewlessValues) +
                             " values from none");
            out.values.assign(a.count * static_cast<std::size_t>(out.components), 0.0);
        }
        if (a.sparse.isSparse) {
            if (Status s = apply_sparse(a, name, out); !s) return s.error();
        }
        return out;
    }

    Result<Accessor> read_n(int index, int components, const std::string& what, std::size_t count = SIZE_MAX) const {
        auto a = read(index, what);
        if (!a) return a;
        if (a->components != components)
            return error("accessor " + std::to_string(index) + " (" + what + ") has " + std::to_string(a->components) +
                         " components, expected " + std::to_string(components));
        if (count != SIZE_MAX && a->count != count)
            return error("accessor " + std::to_string(index) + " (" + what + ") has " + std::to_string(a->count) +
                         " elements, expected " + std::to_string(count));
        return a;
    }

private:
    // Where an accessor's (or a sparse part's) elements lie: a buffer view, a byte offset into
    // it, how many elements of how many components of which type, and whether the view's
    // byteStride applies (sparse indices and values are tightly packed).
    struct Span {
        int view;
        std::size_t offset, count;
        int component_type, components;
        bool normalized, strided;
    };

    // Elements of an accessor without a buffer view: at most this many values (128 MB as
    // doubles), where the others are bounded by the bytes of their buffers.
    static constexpr std::size_t kMaxViewlessValues = std::size_t{1} << 24;

    // Decodes a span into out (count * components doubles), with every range checked before
    // anything is allocated and every value finite and within 32-bit float range (Vergence
    // keeps them as floats).
    Status elements(const Span& s, const std::string& name, std::vector<double>& out) const {
        const int csize = tg::GetComponentSizeInBytes(static_cast<std::uint32_t>(s.component_type));
        if (csize <= 0)
            return error(name + " has component type " + std::to_string(s.component_type) +
                         ", which glTF does not define");
        if (s.view < 0 || static_cast<std::size_t>(s.view) >= m_.bufferViews.size())
            return error(name + " names buffer view " + std::to_string(s.view) + ", which does not exist");
        const tg::BufferView& v = m_.bufferViews[static_cast<std::size_t>(s.view)];
        if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= m_.buffers.size())
            return error(name + ": its buffer view names buffer " + std::to_string(v.buffer) +
                         ", which does not exist");
        const std::vector<unsigned char>& data = m_.buffers[static_cast<std::size_t>(v.buffer)].data;
        const std::size_t element = static_cast<std::size_t>(csize) * static_cast<std::size_t>(s.components);
        const std::size_t stride = s.strided && v.byteStride ? v.byteStride : element;
        if (stride < element)
            return error(name + ": byte stride " + std::to_string(v.byteStride) + " is smaller than an element");
        if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
            return error(name + ": its buffer view runs past the end of buffer " + std::to_string(v.buffer) +
                         " (missing or short buffer?)");
        if (s.count && (s.offset > v.byteLength || (s.count - 1) * stride + element > v.byteLength - s.offset))
            return error(name + " runs past the end of its buffer view");
        const unsigned char* base = data.data() + v.byteOffset + s.offset;
        out.assign(s.count * static_cast<std::size_t>(s.components), 0.0);
        for (std::size_t i = 0; i < s.count; ++i) {
            const unsigned char* e = base + i * stride;
            for (int c = 0; c < s.components; ++c) {
                const double x = component(e + static_cast<std::size_t>(c) * static_cast<std::size_t>(csize),
                                           s.component_type, s.normalized);
                if (!std::isfinite(x))
                    return error(name + " holds NaN or infinity (element " + std::to_string(i) + ")");
                if (std::abs(x) > std::numeric_limits<float>::max())
                    return error(name + " holds " + std::to_string(x) + ", outside the 32-bit float range (element " +
                                 std::to_string(i) + ")");
                out[i * static_cast<std::size_t>(s.components) + static_cast<std::size_t>(c)] = x;
            }
        }
        return {};
    }

    static double component(const unsigned char* p, int type, bool normalized) {
        switch (type) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float f;
                std::memcpy(&f, p, 4);
                return f;
            }
            case TINYGLTF_COMPONENT_TYPE_DOUBLE: {
                double d;
                std::memcpy(&d, p, 8);
                return d;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const double x = static_cast<std::int8_t>(*p);
                return normalized ? std::max(x / 127.0, -1.0) : x;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t u;
                std::memcpy(&u, p, 2);
                return normalized ? u / 65535.0 : u;
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t i;
                std::memcpy(&i, p, 2);
                return normalized ? std::max(i / 32767.0, -1.0) : i;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                std::uint32_t u;
                std::memcpy(&u, p, 4);
                return u;
            }
            default: {
                std::int32_t i;
                std::memcpy(&i, p, 4);
                return i;
            }  // INT: the only size-4 type left
        }
    }

    // glTF 2.0 section 3.6.2.3: `count` indices, strictly increasing and below the accessor's
    // count, name the elements that `count` values replace.
    Status apply_sparse(const tg::Accessor& a, const std::string& name, Accessor& out) const {
        const auto& sp = a.sparse;
        const std::string sname = name + " sparse";
        if (sp.count < 1 || static_cast<std::size_t>(sp.count) > a.count)
            return error(sname + " count " + std::to_string(sp.count) + " is not from 1 to the accessor's " +
                         std::to_string(a.count));
        const int it = sp.indices.componentType;
        if (it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            it != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            return error(sname + " indices have component type " + std::to_string(it) + ", not 5121, 5123 or 5125");
        if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0) return error(sname + " has a negative byteOffset");
        const auto n = static_cast<std::size_t>(sp.count);
        std::vector<double> idx, vals;
        if (Status s = elements(
                {sp.indices.bufferView, static_cast<std::size_t>(sp.indices.byteOffset), n, it, 1, false, false},
                sname + " indices", idx);
            !s)
            return s;
        if (Status s = elements({sp.values.bufferView, static_cast<std::size_t>(sp.values.byteOffset), n,
                                 a.componentType, out.components, a.normalized, false},
                                sname + " values", vals);
            !s)
            return s;
        for (std::size_t i = 0; i < n; ++i) {
            if (idx[i] >= static_cast<double>(a.count))
                return error(sname + " index " + std::to_string(i) + " is " +
                             std::to_string(static_cast<std::uint64_t>(idx[i])) + ", past the accessor's " +
                             std::to_string(a.count) + " elements");
            if (i && idx[i] <= idx[i - 1])
                return error(sname + " indices do not increase: index " + std::to_string(i) + " is " +
                             std::to_string(static_cast<std::uint64_t>(idx[i])) + " after " +
                             std::to_string(static_cast<std::uint64_t>(idx[i - 1])));
            const auto e = static_cast<std::size_t>(idx[i]) * static_cast<std::size_t>(out.components);
            std::copy_n(vals.begin() + static_cast<std::ptrdiff_t>(i) * out.components, out.components,
                        out.values.begin() + static_cast<std::ptrdiff_t>(e));
        }
        return {};
    }

    const tg::Model& m_;
    std::string origin_;
};

Status load_primitive(const Reader& r, const tg::Model& m, const tg::Primitive& p, const std::string& where,
                      GltfPrimitive& out, std::vector<std::string>& warnings) {
    auto attr = [&](const char* name) -> int {
        auto it = p.attributes.find(name);
        return it == p.attributes.end() ? -1 : it->second;
    };
    if (attr("POSITION") < 0) return r.error(where + " has no POSITION");
    auto pos = r.read_n(attr("POSITION"), 3, where + " POSITION");
    if (!pos) return pos.error();
    const std::size_t n = pos->count;
    out.skin.positions.resize(n);
    for (std::size_t i = 0; i < n; ++i) out.skin.positions[i] = {pos->at(i, 0), pos->at(i, 1), pos->at(i, 2)};
    if (attr("NORMAL") >= 0) {
        auto nor = r.read_n(attr("NORMAL"), 3, where + " NORMAL", n);
        if (!nor) return nor.error();
        out.skin.normals.resize(n);
        for (std::size_t i = 0; i < n; ++i) out.skin.normals[i] = {nor->at(i, 0), nor->at(i, 1), nor->at(i, 2)};
    }
    if (attr("TEXCOORD_0") >= 0) {
        auto uv = r.read_n(attr("TEXCOORD_0"), 2, where + " TEXCOORD_0", n);
        if (!uv) return uv.error();
        out.uvs.resize(n);
        for (std::size_t i = 0; i < n; ++i) out.uvs[i] = {uv->at(i, 0), uv->at(i, 1)};
    }
    if (attr("COLOR_0") >= 0) {
        auto col = r.read(attr("COLOR_0"), where + " COLOR_0");
        if (!col) return col.error();
        if (col->count != n || (col->components != 3 && col->components != 4))
            return r.error(where + " COLOR_0 must be VEC3 or VEC4 with one element per vertex");
        out.colors.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            out.colors[i] = {col->at(i, 0), col->at(i, 1), col->at(i, 2), col->components == 4 ? col->at(i, 3) : 1.0};
    }
    for (int set = 0;; ++set) {
        const std::string js = "JOINTS_" + std::to_string(set), ws = "WEIGHTS_" + std::to_string(set);
        if (attr(js.c_str()) < 0 && attr(ws.c_str()) < 0) break;
        if (attr(js.c_str()) < 0 || attr(ws.c_str()) < 0)
            return r.error(where + " has " + (attr(js.c_str()) < 0 ? ws : js) + " without its pair");
        auto j = r.read_n(attr(js.c_str()), 4, where + " " + js, n);
        if (!j) return j.error();
        auto w = r.read_n(attr(ws.c_str()), 4, where + " " + ws, n);
        if (!w) return w.error();
        std::vector<glm::u16vec4> jv(n);
        std::vector<glm::vec4> wv(n);
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < 4; ++c) {
                const double x = j->at(i, c);
                if (x < 0 || x > 65535 || x != std::floor(x))
                    return r.error(where + " " + js + " (accessor " + std::to_string(attr(js.c_str())) + ") vertex " +
                                   std::to_string(i) + " has joint index " + std::to_string(x));
                jv[i][c] = static_cast<std::uint16_t>(x);
                wv[i][c] = static_cast<float>(w->at(i, c));
                if (wv[i][c] < 0)
                    return r.error(where + " " + ws + " (accessor " + std::to_string(attr(ws.c_str())) + ") vertex " +
                                   std::to_string(i) + " has a negative weight");
            }
        out.skin.joints.push_back(std::move(jv));
        out.skin.weights.push_back(std::move(wv));
    }
    // Weights normalized to sum to 1 over every set (exporters round them).
    std::size_t unweighted = 0;
    for (std::size_t i = 0; i < n && !out.skin.weights.empty(); ++i) {
        double sum = 0;
        for (const auto& set : out.skin.weights) sum += static_cast<double>(set[i].x + set[i].y + set[i].z + set[i].w);
        if (sum <= 0) {
            ++unweighted;
            continue;
        }
        for (auto& set : out.skin.weights) set[i] = glm::vec4(glm::dvec4(set[i]) / sum);
    }
    if (unweighted)
        warnings.push_back(where + ": " + std::to_string(unweighted) +
                           " vertices have no weight (they collapse to the origin)");
    if (p.indices >= 0) {
        auto idx = r.read_n(p.indices, 1, where + " indices");
        if (!idx) return idx.error();
        std::vector<std::uint32_t> raw(idx->count);
        for (std::size_t i = 0; i < idx->count; ++i) {
            const double x = idx->values[i];
            if (x < 0 || x >= static_cast<double>(n))
                return r.error(where + " indices (accessor " + std::to_string(p.indices) + ") element " +
                               std::to_string(i) + " is " + std::to_string(static_cast<long long>(x)) + ", past the " +
                               std::to_string(n) + " vertices");
            raw[i] = static_cast<std::uint32_t>(x);
        }
        out.indices = std::move(raw);
    } else {
        out.indices.resize(n);
        for (std::size_t i = 0; i < n; ++i) out.indices[i] = static_cast<std::uint32_t>(i);
    }
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    if (mode == TINYGLTF_MODE_TRIANGLE_STRIP || mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        std::vector<std::uint32_t> tri;
        for (std::size_t i = 2; i < out.indices.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
                tri.insert(tri.end(), {out.indices[0], out.indices[i - 1], out.indices[i]});
            else if (i % 2 == 0) tri.insert(tri.end(), {out.indices[i - 2], out.indices[i - 1], out.indices[i]});
            else tri.insert(tri.end(), {out.indices[i - 1], out.indices[i - 2], out.indices[i]});
        }
        out.indices = std::move(tri);
    } else if (mode != TINYGLTF_MODE_TRIANGLES) {
        warnings.push_back(where + ": points and lines are not drawn");
        out.indices.clear();
    }
    out.indices.resize(out.indices.size() / 3 * 3);
    out.material = p.material;
    if (out.material >= static_cast<int>(m.materials.size()))
        return r.error(where + " names material " + std::to_string(out.material) + ", which does not exist");
    return {};
}

std::string node_name(const tg::Model& m, int i) {
    const std::string& name = m.nodes[static_cast<std::size_t>(i)].name;
    return "node " + std::to_string(i) + (name.empty() ? "" : " (" + name + ")");
}

// What a quaternion may miss unit length by: glTF-Validator's unitLengthThresholdVec4
// (lib/src/errors.dart), a little more than what signed 8-bit quantization leaves.
constexpr double kUnitQuaternionTolerance = 0.00769;

std::string numbers_text(const std::vector<double>& v) {
    std::string s = "(";
    for (std::size_t k = 0; k < v.size(); ++k) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%s%.9g", k ? ", " : "", v[k]);
        s += buf;
    }
    return s + ")";
}

// A node's local transform (glTF 2.0 section 5.25): numbers finite and within 32-bit float
// range (the joint matrices are floats); the rotation a unit quaternion within the
// validator's tolerance, then normalized; a matrix decomposable to TRS, so its last row is
// 0 0 0 1 (glTF-Validator's NODE_MATRIX_NON_TRS starts there).
Status read_transform(const Reader& r, const tg::Node& tn, const std::string& where, GltfNode& g) {
    for (const auto* v : {&tn.translation, &tn.rotation, &tn.scale, &tn.matrix})
        for (double x : *v)
            if (!(std::abs(x) <= std::numeric_limits<float>::max()))
                return r.error(where + " has " +
                               (v == &tn.translation ? "translation "
                                : v == &tn.rotation  ? "rotation "
                                : v == &tn.scale     ? "scale "
                                                     : "matrix ") +
                               numbers_text(*v) + ", which is not finite in 32-bit floats");
    if (tn.translation.size() == 3) g.translation = {tn.translation[0], tn.translation[1], tn.translation[2]};
    if (tn.rotation.size() == 4) {
        const glm::dquat q(tn.rotation[3], tn.rotation[0], tn.rotation[1], tn.rotation[2]);
        const double len = glm::length(q);
        if (!(std::abs(len - 1.0) <= kUnitQuaternionTolerance))
            return r.error(where + " has rotation " + numbers_text(tn.rotation) + " of length " + std::to_string(len) +
                           "; a rotation is a unit quaternion (x, y, z, w)");
        g.rotation = q / len;
    }
    if (tn.scale.size() == 3) g.scale = {tn.scale[0], tn.scale[1], tn.scale[2]};
    if (tn.matrix.size() == 16) {
        if (tn.matrix[3] != 0 || tn.matrix[7] != 0 || tn.matrix[11] != 0 || tn.matrix[15] != 1)
            return r.error(where + " has a matrix whose last row is " +
                           numbers_text({tn.matrix[3], tn.matrix[7], tn.matrix[11], tn.matrix[15]}) +
                           ", not (0, 0, 0, 1): a node's matrix is a translation, rotation and scale");
        g.matrix = glm::make_mat4(tn.matrix.data());
    }
    return {};
}

// How deep a node hierarchy may go: far past real rigs (tens of levels), and shallow enough
// for the scene graph's recursive walks.
constexpr int kMaxNodeDepth = 1024;

// glTF 2.0 section 3.5.3: the nodes form disjoint strict trees. With one parent at most per
// node (checked as children are read), what is left is a cycle: a walk up from each node,
// once per node, finds it, and the depth of every node with it.
Status check_hierarchy(const Reader& r, const tg::Model& m, const std::vector<GltfNode>& nodes) {
    constexpr int kUnseen = -1, kOnWalk = -2;
    std::vector<int> depth(nodes.size(), kUnseen), walk;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        walk.clear();
        int p = static_cast<int>(i);
        while (p >= 0 && depth[static_cast<std::size_t>(p)] == kUnseen) {
            depth[static_cast<std::size_t>(p)] = kOnWalk;
            walk.push_back(p);
            p = nodes[static_cast<std::size_t>(p)].parent;
        }
        if (p >= 0 && depth[static_cast<std::size_t>(p)] == kOnWalk) {
            // The walk went child to parent; the cycle, parent to child, is its tail reversed.
            std::string cycle = std::to_string(p);
            for (auto it = walk.rbegin(); it != walk.rend(); ++it) {
                cycle += " -> " + std::to_string(*it);
                if (*it == p) break;
            }
            return r.error(node_name(m, p) + " is its own descendant (a cycle of children: " + cycle +
                           "); glTF nodes form trees");
        }
        int d = p < 0 ? -1 : depth[static_cast<std::size_t>(p)];
        for (auto it = walk.rbegin(); it != walk.rend(); ++it) {
            depth[static_cast<std::size_t>(*it)] = ++d;
            if (d >= kMaxNodeDepth)
                return r.error(node_name(m, *it) + " lies " + std::to_string(d) +
                               " levels below its root; Vergence reads hierarchies up to " +
                               std::to_string(kMaxNodeDepth - 1) + " levels deep");
        }
    }
    return {};
}

// An animation sampler (glTF 2.0 section 3.11): key times finite, from 0 and strictly
// increasing; output values finite (the accessor reader sees to that).
Result<GltfSampler> read_sampler(const Reader& r, const tg::AnimationSampler& ts, const std::string& where) {
    GltfSampler gs;
    if (ts.interpolation == "STEP") gs.interpolation = GltfSampler::Interpolation::step;
    else if (ts.interpolation == "CUBICSPLINE") gs.interpolation = GltfSampler::Interpolation::cubicspline;
    else if (ts.interpolation.empty() || ts.interpolation == "LINEAR")
        gs.interpolation = GltfSampler::Interpolation::linear;
    else return r.error(where + " has interpolation " + ts.interpolation);
    auto in = r.read_n(ts.input, 1, where + " input");
    if (!in) return in.error();
    for (std::size_t k = 0; k < in->count; ++k) {
        gs.times.push_back(static_cast<float>(in->values[k]));
        if (gs.times[k] < 0)
            return r.error(where + " key " + std::to_string(k) + " is at " + std::to_string(gs.times[k]) +
                           " s; key times start at 0 or later");
        if (k && !(gs.times[k] > gs.times[k - 1]))
            return r.error(where + " key times do not increase: key " + std::to_string(k) + " at " +
                           std::to_string(gs.times[k]) + " s after " + std::to_string(gs.times[k - 1]) + " s");
    }
    auto outv = r.read(ts.output, where + " output");
    if (!outv) return outv.error();
    gs.components = outv->components;
    for (std::size_t k = 0; k < outv->count; ++k) {
        glm::vec4 v(0.0f);
        for (int c = 0; c < std::min(outv->components, 4); ++c) v[c] = static_cast<float>(outv->at(k, c));
        gs.values.push_back(v);
    }
    return gs;
}

// What a channel needs of its sampler: a value per key (three with CUBICSPLINE: in-tangent,
// value, out-tangent), of the path's size (VEC3 for translation and scale, VEC4 for
// rotation), and for rotations unit quaternions within the validator's tolerance.
Status check_channel(const Reader& r, const GltfSampler& s, GltfChannel::Path path, const std::string& where) {
    const bool cubic = s.interpolation == GltfSampler::Interpolation::cubicspline;
    const std::size_t per_key = cubic ? 3 : 1;
    if (s.times.empty()) return r.error(where + ": the sampler has no keys");
    if (s.values.size() != s.times.size() * per_key)
        return r.error(where + ": " + std::to_string(s.values.size()) + " output values for " +
                       std::to_string(s.times.size()) + " keys" + (cubic ? " (CUBICSPLINE takes three a key)" : ""));
    const int want = path == GltfChannel::Path::rotation ? 4 : 3;
    if (s.components != want)
        return r.error(where + ": output values have " + std::to_string(s.components) + " components, expected " +
                       std::to_string(want));
    if (path != GltfChannel::Path::rotation) return {};
    for (std::size_t k = 0; k < s.times.size(); ++k) {
        const double len = glm::length(glm::dvec4(s.values[cubic ? 3 * k + 1 : k]));
        if (!(std::abs(len - 1.0) <= kUnitQuaternionTolerance))
            return r.error(where + ": key " + std::to_string(k) + " rotation has length " + std::to_string(len) +
                           "; a rotation is a unit quaternion");
    }
    return {};
}

// The files a model names (buffers and images by URI), read for tinygltf through
// base/input_file.h: only regular files, so a URI naming a directory, a FIFO or a device is
// an error, never a hang. tinygltf looks for a URI beside the model and then in the current
// folder; only the first is glTF's rule (relative URIs resolve against the file's location,
// section 2.8), so only paths under the model's folder exist to it. A URI may climb out with
// "../", as tinygltf allows; what it names is read with the same checks.
struct ExternalFiles {
    std::string base;  // the model's folder, never empty ("." for the current one)
    std::string error;  // the first file there that exists but could not be read
    std::string missing;  // the first file that is not there
};

bool external_exists(const std::string& path, void* user) {
    const std::string& base = static_cast<const ExternalFiles*>(user)->base;
    const std::string prefix = base.back() == '/' ? base : base + "/";
    return path.compare(0, prefix.size(), prefix) == 0;  // read_external says whether it is there
}

std::string expand_nothing(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion

bool read_external(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    auto& files = *static_cast<ExternalFiles*>(user);
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        // Missing: tinygltf decides (a buffer is an error, an image a warning).
        *err = "cannot read " + path + ": " + std::strerror(errno);
        if (files.missing.empty()) files.missing = *err;
        return false;
    }
    auto bytes = read_input_file(path);
    if (!bytes) {
        if (files.error.empty()) files.error = bytes.error().message;
        *err = bytes.error().message;
        return false;
    }
    out->assign(bytes->begin(), bytes->end());
    return true;
}

bool write_nothing(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    *err = "a model is never written";
    return false;
}

// The JSON of a .gltf, or the JSON chunk of a .glb (bytes 20 on, as long as its header
// says; glTF 2.0 section 4.4), clamped to the bytes there are.
std::string_view json_text(std::span<const std::uint8_t> bytes, bool binary) {
    const char* text = reinterpret_cast<const char*>(bytes.data());
    if (!binary) return {text, bytes.size()};
    if (bytes.size() < 20) return {};
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);  // little-endian, as glTF and x86
    return {text + 20, std::min<std::size_t>(length, bytes.size() - 20)};
}

Result<GltfModel> convert(const tg::Model& m, const std::string& origin, std::vector<std::string> warnings) {
    const Reader r(m, origin);
    GltfModel out;
    out.warnings = std::move(warnings);
    const auto n_nodes = static_cast<int>(m.nodes.size());
    out.nodes.resize(m.nodes.size());
    for (int i = 0; i < n_nodes; ++i) {
        const tg::Node& tn = m.nodes[static_cast<std::size_t>(i)];
        GltfNode& g = out.nodes[static_cast<std::size_t>(i)];
        g.name = tn.name;
        g.mesh = tn.mesh;
        g.skin = tn.skin;
        const std::string where = node_name(m, i);
        if (g.mesh >= static_cast<int>(m.meshes.size()))
            return r.error(where + " names mesh " + std::to_string(g.mesh) + ", which does not exist");
        if (g.skin >= static_cast<int>(m.skins.size()))
            return r.error(where + " names skin " + std::to_string(g.skin) + ", which does not exist");
        if (Status s = read_transform(r, tn, where, g); !s) return s.error();
        for (int c : tn.children) {
            if (c == i)
                return r.error(where + " is its own child (glTF nodes form trees: no node is its own descendant)");
            if (c < 0 || c >= n_nodes)
                return r.error(where + " has child " + std::to_string(c) + ", which does not exist");
            GltfNode& child = out.nodes[static_cast<std::size_t>(c)];
            if (child.parent == i) return r.error(where + " lists child " + std::to_string(c) + " twice");
            if (child.parent >= 0)
                return r.error(node_name(m, c) + " has two parents, node " + std::to_string(child.parent) +
                               " and node " + std::to_string(i) +
                               " (glTF nodes form disjoint trees: a node has one parent at most)");
            child.parent = i;
            g.children.push_back(c);
        }
    }
    if (Status s = check_hierarchy(r, m, out.nodes); !s) return s.error();
    if (m.defaultScene >= static_cast<int>(m.scenes.size()))
        return r.error("the default scene " + std::to_string(m.defaultScene) + " does not exist (the file has " +
                       std::to_string(m.scenes.size()) + ")");
    const int scene = m.defaultScene >= 0 ? m.defaultScene : (m.scenes.empty() ? -1 : 0);
    if (scene >= 0) {
        std::vector<char> listed(m.nodes.size(), 0);
        const std::string where = "scene " + std::to_string(scene);
        for (int n : m.scenes[static_cast<std::size_t>(scene)].nodes) {
            if (n < 0 || n >= n_nodes)
                return r.error(where + " names node " + std::to_string(n) + ", which does not exist");
            const auto u = static_cast<std::size_t>(n);
            if (out.nodes[u].parent >= 0)
                return r.error(where + " lists node " + std::to_string(n) + ", a child of node " +
                               std::to_string(out.nodes[u].parent) + " (a scene lists the roots of its trees)");
            if (listed[u]) return r.error(where + " lists node " + std::to_string(n) + " twice");
            listed[u] = 1;
            out.roots.push_back(n);
        }
    } else {
        for (int i = 0; i < n_nodes; ++i)
            if (out.nodes[static_cast<std::size_t>(i)].parent < 0) out.roots.push_back(i);
    }
    for (std::size_t i = 0; i < m.images.size(); ++i) {
        const tg::Image& im = m.images[i];
        GltfImage g;
        if (im.width > 0 && im.height > 0 && im.bits == 8 && (im.component == 3 || im.component == 4) &&
            im.image.size() == static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height) *
                                   static_cast<std::size_t>(im.component)) {
            g.width = im.width;
            g.height = im.height;
            g.rgba.resize(static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height) * 4, 255);
            for (std::size_t p = 0; p < static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height); ++p)
                for (int c = 0; c < im.component; ++c)
                    g.rgba[p * 4 + static_cast<std::size_t>(c)] =
                        im.image[p * static_cast<std::size_t>(im.component) + static_cast<std::size_t>(c)];
        } else {
            out.warnings.push_back(origin + ": image " + std::to_string(i) +
                                   " could not be read; its materials use their colour factor");
        }
        out.images.push_back(std::move(g));
    }
    for (std::size_t i = 0; i < m.materials.size(); ++i) {
        const tg::Material& tm = m.materials[i];
        GltfMaterial g;
        g.name = tm.name;
        const auto& f = tm.pbrMetallicRoughness.baseColorFactor;
        if (f.size() == 4) g.base_color = {f[0], f[1], f[2], f[3]};
        g.double_sided = tm.doubleSided;
        const int tex = tm.pbrMetallicRoughness.baseColorTexture.index;
        if (tex >= 0) {
            if (tex >= static_cast<int>(m.textures.size()))
                return r.error("material " + std::to_string(i) + " names texture " + std::to_string(tex) +
                               ", which does not exist");
            const int src = m.textures[static_cast<std::size_t>(tex)].source;
            if (src >= static_cast<int>(out.images.size()))
                return r.error("texture " + std::to_string(tex) + " names image " + std::to_string(src) +
                               ", which does not exist");
            if (src >= 0 && src < static_cast<int>(out.images.size()) &&
                !out.images[static_cast<std::size_t>(src)].rgba.empty())
                g.base_color_image = src;
        }
        out.materials.push_back(g);
    }
    for (std::size_t i = 0; i < m.meshes.size(); ++i) {
        GltfMesh g;
        g.name = m.meshes[i].name;
        for (std::size_t k = 0; k < m.meshes[i].primitives.size(); ++k) {
            GltfPrimitive p;
            const std::string where = "mesh " + std::to_string(i) + (g.name.empty() ? "" : " (" + g.name + ")") +
                                      " primitive " + std::to_string(k);
            if (Status s = load_primitive(r, m, m.meshes[i].primitives[k], where, p, out.warnings); !s)
                return s.error();
            g.primitives.push_back(std::move(p));
        }
        out.meshes.push_back(std::move(g));
    }
    for (std::size_t i = 0; i < m.skins.size(); ++i) {
        const tg::Skin& ts = m.skins[i];
        GltfSkin g;
        g.name = ts.name;
        const std::string where = "skin " + std::to_string(i) + (ts.name.empty() ? "" : " (" + ts.name + ")");
        for (int j : ts.joints) {
            if (j < 0 || j >= n_nodes)
                return r.error(where + " has joint node " + std::to_string(j) + ", which does not exist");
            g.joints.push_back(j);
        }
        g.inverse_bind.assign(g.joints.size(), glm::mat4(1.0f));
        if (ts.inverseBindMatrices >= 0) {
            auto ibm = r.read_n(ts.inverseBindMatrices, 16, where + " inverseBindMatrices", g.joints.size());
            if (!ibm) return ibm.error();
            for (std::size_t j = 0; j < g.joints.size(); ++j) {
                float v[16];
                for (int c = 0; c < 16; ++c) v[c] = static_cast<float>(ibm->at(j, c));
                g.inverse_bind[j] = glm::make_mat4(v);
            }
        }
        out.skins.push_back(std::move(g));
    }
    // A skinned node's primitives may only name joints its skin has.
    for (int i = 0; i < n_nodes; ++i) {
        const GltfNode& n = out.nodes[static_cast<std::size_t>(i)];
        if (n.mesh < 0) continue;
        const GltfMesh& mesh = out.meshes[static_cast<std::size_t>(n.mesh)];
        for (std::size_t k = 0; k < mesh.primitives.size(); ++k) {
            const GltfPrimitive& p = mesh.primitives[k];
            if (!p.skinned()) continue;
            if (n.skin < 0) {
                out.warnings.push_back("node " + std::to_string(i) + ": mesh " + std::to_string(n.mesh) +
                                       " has joints but the node has no skin; drawn at rest");
                continue;
            }
            const std::size_t joints = out.skins[static_cast<std::size_t>(n.skin)].joints.size();
            for (const auto& set : p.skin.joints)
                for (std::size_t v = 0; v < set.size(); ++v)
                    for (int c = 0; c < 4; ++c)
                        if (set[v][c] >= joints)
                            return r.error("node " + std::to_string(i) + " mesh " + std::to_string(n.mesh) +
                                           " primitive " + std::to_string(k) + ": vertex " + std::to_string(v) +
                                           " names joint " + std::to_string(set[v][c]) + " of skin " +
                                           std::to_string(n.skin) + ", which has " + std::to_string(joints));
        }
    }
    for (std::size_t i = 0; i < m.animations.size(); ++i) {
        const tg::Animation& ta = m.animations[i];
        GltfAnimation g;
        g.name = ta.name;
        const std::string where = "animation " + std::to_string(i) + (ta.name.empty() ? "" : " (" + ta.name + ")");
        for (std::size_t s = 0; s < ta.samplers.size(); ++s) {
            auto gs = read_sampler(r, ta.samplers[s], where + " sampler " + std::to_string(s));
            if (!gs) return gs.error();
            if (!gs->times.empty()) g.duration_s = std::max(g.duration_s, static_cast<double>(gs->times.back()));
            g.samplers.push_back(std::move(*gs));
        }
        for (std::size_t k = 0; k < ta.channels.size(); ++k) {
            const tg::AnimationChannel& tc = ta.channels[k];
            const std::string cw = where + " channel " + std::to_string(k);
            GltfChannel c;
            c.node = tc.target_node;
            c.sampler = tc.sampler;
            if (c.sampler < 0 || c.sampler >= static_cast<int>(g.samplers.size()))
                return r.error(cw + " names sampler " + std::to_string(c.sampler) + ", which does not exist");
            // Without a node the target is an extension's (glTF 2.0 section 5.6): not animated here.
            if (c.node < 0) continue;
            if (c.node >= n_nodes)
                return r.error(cw + " animates node " + std::to_string(c.node) + ", which does not exist");
            if (tc.target_path == "translation") c.path = GltfChannel::Path::translation;
            else if (tc.target_path == "rotation") c.path = GltfChannel::Path::rotation;
            else if (tc.target_path == "scale") c.path = GltfChannel::Path::scale;
            else if (tc.target_path == "weights") c.path = GltfChannel::Path::weights;
            else return r.error(cw + " animates path " + tc.target_path);
            if (c.path != GltfChannel::Path::weights) {
                if (Status st =
                        check_channel(r, g.samplers[static_cast<std::size_t>(c.sampler)], c.path,
                                      cw + " (" + tc.target_path + ", sampler " + std::to_string(c.sampler) + ")");
                    !st)
                    return st.error();
            }
            g.channels.push_back(c);
        }
        out.animations.push_back(std::move(g));
    }
    return out;
}

}  // namespace

Result<GltfModel> GltfModel::load_from_memory(std::span<const std::uint8_t> bytes, const std::string& base_dir,
                                              const std::string& origin) {
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (bytes.size() > 0x7fffffff) return Error{origin + ": too large"};
    // The JSON is checked before any parse: tinygltf's recursive parser overflows the stack
    // on deep nesting, and drops numbers of the wrong type or sign.
    const std::string_view json = json_text(bytes, binary);
    if (Status s = check_json_nesting(json, binary ? origin + " (JSON chunk)" : origin); !s) return s.error();
    if (Status s = check_gltf_json(json, origin); !s) return s.error();
    tg::Model m;
    tg::TinyGLTF loader;
    ExternalFiles files{base_dir.empty() ? "." : base_dir, {}, {}};
    loader.SetFsCallbacks({external_exists, expand_nothing, read_external, write_nothing, &files});
    std::string err, warn;
    const bool ok = binary ? loader.LoadBinaryFromMemory(&m, &err, &warn, bytes.data(),
                                                         static_cast<unsigned>(bytes.size()), files.base)
                           : loader.LoadASCIIFromString(&m, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                                        static_cast<unsigned>(bytes.size()), files.base);
    if (!files.error.empty()) return Error{origin + ": " + files.error};
    if (!ok && !files.missing.empty()) return Error{origin + ": " + files.missing + " (a file the model names)"};
    auto lines = [](std::string s) {
        while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
        for (char& c : s)
            if (c == '\n') c = ';';
        return s;
    };
    if (!ok) return Error{origin + ": not a glTF file tinygltf can read: " + lines(err.empty() ? warn : err)};
    std::vector<std::string> warnings;
    if (!warn.empty()) warnings.push_back(origin + ": " + lines(warn));
    return convert(m, origin, std::move(warnings));
}

Result<GltfModel> GltfModel::load(const std::string& path) {
    auto bytes = read_input_file(path);
    if (!bytes) return bytes.error();
    return load_from_memory({reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size()},
                            std::filesystem::path(path).parent_path().string(), path);
}

Result<GltfModelAndClip> load_model_and_clip(const std::string& path, const std::string& clip) {
    auto model = GltfModel::load(path);
    if (!model) return model.error();
    GltfModelAndClip out{std::move(*model), -1};
    if (!out.model.animations.empty() || !clip.empty()) {
        auto a = out.model.find_animation(clip);
        if (!a) return Error{path + ": " + a.error().message};
        out.clip = *a;
    }
    return out;
}

}  // namespace vergence::runtime
