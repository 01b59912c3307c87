#include "runtime/gltf/gltf_model.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <tiny_gltf.h>

namespace vergence::runtime {
namespace {

namespace tg = tinygltf;

// An accessor's elements as doubles, n components each, with every index and range checked.
struct Accessor {
    std::vector<double> values;
    int components = 0;
    std::size_t count = 0;
    double at(std::size_t i, int c) const { return values[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)]; }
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
        if (a.sparse.isSparse) return error(name + " is sparse, which this loader does not read");
        Accessor out;
        out.components = tg::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
        const int csize = tg::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
        if (out.components <= 0 || csize <= 0) return error(name + " has an unknown type or component type");
        out.count = a.count;
        if (a.count > (1u << 26)) return error(name + " claims " + std::to_string(a.count) + " elements");
        out.values.assign(a.count * static_cast<std::size_t>(out.components), 0.0);
        if (a.bufferView < 0) return out;  // all zeros, as the spec says
        if (static_cast<std::size_t>(a.bufferView) >= m_.bufferViews.size())
            return error(name + " names buffer view " + std::to_string(a.bufferView) + ", which does not exist");
        const tg::BufferView& v = m_.bufferViews[static_cast<std::size_t>(a.bufferView)];
        if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= m_.buffers.size())
            return error(name + ": its buffer view names buffer " + std::to_string(v.buffer) + ", which does not exist");
        const std::vector<unsigned char>& data = m_.buffers[static_cast<std::size_t>(v.buffer)].data;
        const std::size_t element = static_cast<std::size_t>(csize) * static_cast<std::size_t>(out.components);
        const std::size_t stride = v.byteStride ? v.byteStride : element;
        if (stride < element) return error(name + ": byte stride " + std::to_string(v.byteStride) + " is smaller than an element");
        if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
            return error(name + ": its buffer view runs past the end of buffer " + std::to_string(v.buffer) +
                         " (missing or short buffer?)");
        if (a.count && (a.byteOffset > v.byteLength || (a.count - 1) * stride + element > v.byteLength - a.byteOffset))
            return error(name + " runs past the end of its buffer view");
        const unsigned char* base = data.data() + v.byteOffset + a.byteOffset;
        for (std::size_t i = 0; i < a.count; ++i) {
            const unsigned char* e = base + i * stride;
            for (int c = 0; c < out.components; ++c) {
                const unsigned char* p = e + static_cast<std::size_t>(c) * static_cast<std::size_t>(csize);
                double x = 0;
                switch (a.componentType) {
                    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); x = f; break; }
                    case TINYGLTF_COMPONENT_TYPE_DOUBLE: { double d; std::memcpy(&d, p, 8); x = d; break; }
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: x = *p; if (a.normalized) x /= 255.0; break;
                    case TINYGLTF_COMPONENT_TYPE_BYTE: x = static_cast<std::int8_t>(*p); if (a.normalized) x = std::max(x / 127.0, -1.0); break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t s; std::memcpy(&s, p, 2); x = s; if (a.normalized) x /= 65535.0; break; }
                    case TINYGLTF_COMPONENT_TYPE_SHORT: { std::int16_t s; std::memcpy(&s, p, 2); x = s; if (a.normalized) x = std::max(x / 32767.0, -1.0); break; }
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t u; std::memcpy(&u, p, 4); x = u; break; }
                    case TINYGLTF_COMPONENT_TYPE_INT: { std::int32_t s; std::memcpy(&s, p, 4); x = s; break; }
                    default: return error(name + " has component type " + std::to_string(a.componentType));
                }
                out.values[i * static_cast<std::size_t>(out.components) + static_cast<std::size_t>(c)] = x;
            }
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
        for (double x : a->values)
            if (!std::isfinite(x)) return error("accessor " + std::to_string(index) + " (" + what + ") holds NaN or infinity");
        return a;
    }

private:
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
        if (attr(js.c_str()) < 0 || attr(ws.c_str()) < 0) return r.error(where + " has " + (attr(js.c_str()) < 0 ? ws : js) + " without its pair");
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
    if (unweighted) warnings.push_back(where + ": " + std::to_string(unweighted) + " vertices have no weight (they collapse to the origin)");
    if (p.indices >= 0) {
        auto idx = r.read_n(p.indices, 1, where + " indices");
        if (!idx) return idx.error();
        std::vector<std::uint32_t> raw(idx->count);
        for (std::size_t i = 0; i < idx->count; ++i) {
            const double x = idx->values[i];
            if (x < 0 || x >= static_cast<double>(n))
                return r.error(where + " indices (accessor " + std::to_string(p.indices) + ") element " + std::to_string(i) +
                               " is " + std::to_string(static_cast<long long>(x)) + ", past the " + std::to_string(n) + " vertices");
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
            if (mode == TINYGLTF_MODE_TRIANGLE_FAN) tri.insert(tri.end(), {out.indices[0], out.indices[i - 1], out.indices[i]});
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
        const std::string where = "node " + std::to_string(i) + (tn.name.empty() ? "" : " (" + tn.name + ")");
        if (g.mesh >= static_cast<int>(m.meshes.size())) return r.error(where + " names mesh " + std::to_string(g.mesh) + ", which does not exist");
        if (g.skin >= static_cast<int>(m.skins.size())) return r.error(where + " names skin " + std::to_string(g.skin) + ", which does not exist");
        if (tn.translation.size() == 3) g.translation = {tn.translation[0], tn.translation[1], tn.translation[2]};
        if (tn.rotation.size() == 4) g.rotation = glm::normalize(glm::dquat(tn.rotation[3], tn.rotation[0], tn.rotation[1], tn.rotation[2]));
        if (tn.scale.size() == 3) g.scale = {tn.scale[0], tn.scale[1], tn.scale[2]};
        if (tn.matrix.size() == 16) g.matrix = glm::make_mat4(tn.matrix.data());
        for (int c : tn.children) {
            if (c < 0 || c >= n_nodes || c == i) return r.error(where + " has child " + std::to_string(c) + ", which does not exist");
            if (out.nodes[static_cast<std::size_t>(c)].parent >= 0 && out.nodes[static_cast<std::size_t>(c)].parent != i)
                return r.error("node " + std::to_string(c) + " has two parents");
            out.nodes[static_cast<std::size_t>(c)].parent = i;
            g.children.push_back(c);
        }
    }
    // No cycles: every node's chain of parents ends.
    for (int i = 0; i < n_nodes; ++i) {
        int p = i, steps = 0;
        while (p >= 0 && steps <= n_nodes) p = out.nodes[static_cast<std::size_t>(p)].parent, ++steps;
        if (steps > n_nodes) return r.error("node " + std::to_string(i) + " is in a cycle of parents");
    }
    const int scene = m.defaultScene >= 0 && m.defaultScene < static_cast<int>(m.scenes.size()) ? m.defaultScene : (m.scenes.empty() ? -1 : 0);
    if (scene >= 0) {
        for (int n : m.scenes[static_cast<std::size_t>(scene)].nodes) {
            if (n < 0 || n >= n_nodes) return r.error("scene " + std::to_string(scene) + " names node " + std::to_string(n) + ", which does not exist");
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
            im.image.size() == static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height) * static_cast<std::size_t>(im.component)) {
            g.width = im.width;
            g.height = im.height;
            g.rgba.resize(static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height) * 4, 255);
            for (std::size_t p = 0; p < static_cast<std::size_t>(im.width) * static_cast<std::size_t>(im.height); ++p)
                for (int c = 0; c < im.component; ++c) g.rgba[p * 4 + static_cast<std::size_t>(c)] = im.image[p * static_cast<std::size_t>(im.component) + static_cast<std::size_t>(c)];
        } else {
            out.warnings.push_back(origin + ": image " + std::to_string(i) + " could not be read; its materials use their colour factor");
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
            if (tex >= static_cast<int>(m.textures.size())) return r.error("material " + std::to_string(i) + " names texture " + std::to_string(tex) + ", which does not exist");
            const int src = m.textures[static_cast<std::size_t>(tex)].source;
            if (src >= 0 && src < static_cast<int>(out.images.size()) && !out.images[static_cast<std::size_t>(src)].rgba.empty()) g.base_color_image = src;
        }
        out.materials.push_back(g);
    }
    for (std::size_t i = 0; i < m.meshes.size(); ++i) {
        GltfMesh g;
        g.name = m.meshes[i].name;
        for (std::size_t k = 0; k < m.meshes[i].primitives.size(); ++k) {
            GltfPrimitive p;
            const std::string where = "mesh " + std::to_string(i) + (g.name.empty() ? "" : " (" + g.name + ")") + " primitive " + std::to_string(k);
            if (Status s = load_primitive(r, m, m.meshes[i].primitives[k], where, p, out.warnings); !s) return s.error();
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
            if (j < 0 || j >= n_nodes) return r.error(where + " has joint node " + std::to_string(j) + ", which does not exist");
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
                out.warnings.push_back("node " + std::to_string(i) + ": mesh " + std::to_string(n.mesh) + " has joints but the node has no skin; drawn at rest");
                continue;
            }
            const std::size_t joints = out.skins[static_cast<std::size_t>(n.skin)].joints.size();
            for (const auto& set : p.skin.joints)
                for (std::size_t v = 0; v < set.size(); ++v)
                    for (int c = 0; c < 4; ++c)
                        if (set[v][c] >= joints)
                            return r.error("node " + std::to_string(i) + " mesh " + std::to_string(n.mesh) + " primitive " + std::to_string(k) +
                                           ": vertex " + std::to_string(v) + " names joint " + std::to_string(set[v][c]) + " of skin " +
                                           std::to_string(n.skin) + ", which has " + std::to_string(joints));
        }
    }
    for (std::size_t i = 0; i < m.animations.size(); ++i) {
        const tg::Animation& ta = m.animations[i];
        GltfAnimation g;
        g.name = ta.name;
        const std::string where = "animation " + std::to_string(i) + (ta.name.empty() ? "" : " (" + ta.name + ")");
        for (std::size_t s = 0; s < ta.samplers.size(); ++s) {
            const tg::AnimationSampler& ts = ta.samplers[s];
            GltfSampler gs;
            if (ts.interpolation == "STEP") gs.interpolation = GltfSampler::Interpolation::step;
            else if (ts.interpolation == "CUBICSPLINE") gs.interpolation = GltfSampler::Interpolation::cubicspline;
            else if (ts.interpolation.empty() || ts.interpolation == "LINEAR") gs.interpolation = GltfSampler::Interpolation::linear;
            else return r.error(where + " sampler " + std::to_string(s) + " has interpolation " + ts.interpolation);
            auto in = r.read_n(ts.input, 1, where + " sampler " + std::to_string(s) + " input");
            if (!in) return in.error();
            for (std::size_t k = 0; k < in->count; ++k) {
                gs.times.push_back(static_cast<float>(in->values[k]));
                if (k && gs.times[k] < gs.times[k - 1]) return r.error(where + " sampler " + std::to_string(s) + ": key times decrease");
            }
            auto outv = r.read(ts.output, where + " sampler " + std::to_string(s) + " output");
            if (!outv) return outv.error();
            const std::size_t per_key = gs.interpolation == GltfSampler::Interpolation::cubicspline ? 3 : 1;
            if (outv->count != gs.times.size() * per_key && outv->components <= 4) {
                // Morph-target weights carry several values per key: not animated here.
                if (outv->components != 1) return r.error(where + " sampler " + std::to_string(s) + ": " + std::to_string(outv->count) +
                                                           " output values for " + std::to_string(gs.times.size()) + " keys");
            }
            for (std::size_t k = 0; k < outv->count; ++k) {
                glm::vec4 v(0.0f);
                for (int c = 0; c < std::min(outv->components, 4); ++c) v[c] = static_cast<float>(outv->at(k, c));
                if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) || !std::isfinite(v.w))
                    return r.error(where + " sampler " + std::to_string(s) + " output holds NaN or infinity");
                gs.values.push_back(v);
            }
            if (!gs.times.empty()) g.duration_s = std::max(g.duration_s, static_cast<double>(gs.times.back()));
            g.samplers.push_back(std::move(gs));
        }
        for (const tg::AnimationChannel& tc : ta.channels) {
            GltfChannel c;
            c.node = tc.target_node;
            c.sampler = tc.sampler;
            if (c.sampler < 0 || c.sampler >= static_cast<int>(g.samplers.size())) return r.error(where + " has a channel with sampler " + std::to_string(c.sampler) + ", which does not exist");
            if (c.node < 0 || c.node >= n_nodes) return r.error(where + " animates node " + std::to_string(c.node) + ", which does not exist");
            if (tc.target_path == "translation") c.path = GltfChannel::Path::translation;
            else if (tc.target_path == "rotation") c.path = GltfChannel::Path::rotation;
            else if (tc.target_path == "scale") c.path = GltfChannel::Path::scale;
            else if (tc.target_path == "weights") c.path = GltfChannel::Path::weights;
            else return r.error(where + " animates path " + tc.target_path);
            const GltfSampler& gs = g.samplers[static_cast<std::size_t>(c.sampler)];
            const std::size_t per_key = gs.interpolation == GltfSampler::Interpolation::cubicspline ? 3 : 1;
            if (c.path != GltfChannel::Path::weights && gs.values.size() != gs.times.size() * per_key)
                return r.error(where + " sampler " + std::to_string(c.sampler) + ": " + std::to_string(gs.values.size()) + " values for " +
                               std::to_string(gs.times.size()) + " keys");
            if (c.path != GltfChannel::Path::weights && gs.times.empty()) return r.error(where + " sampler " + std::to_string(c.sampler) + " has no keys");
            g.channels.push_back(c);
        }
        out.animations.push_back(std::move(g));
    }
    return out;
}

}  // namespace

glm::dvec4 sample(const GltfSampler& s, double t, bool rotation) {
    const std::size_t n = s.times.size();
    const bool cubic = s.interpolation == GltfSampler::Interpolation::cubicspline;
    auto value = [&](std::size_t k) { return glm::dvec4(s.values[cubic ? 3 * k + 1 : k]); };
    auto finish = [&](glm::dvec4 v) {
        if (rotation) {
            const double l = glm::length(v);
            if (l > 0) v /= l;
        }
        return v;
    };
    if (n == 0) return glm::dvec4(0.0);
    if (t <= s.times.front() || n == 1) return finish(value(0));
    if (t >= s.times.back()) return finish(value(n - 1));
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(s.times.begin(), s.times.end(), static_cast<float>(t)) - s.times.begin()) - 1;
    const double t0 = s.times[k], t1 = s.times[k + 1], d = t1 - t0;
    const double u = d > 0 ? std::clamp((t - t0) / d, 0.0, 1.0) : 0.0;
    switch (s.interpolation) {
        case GltfSampler::Interpolation::step: return finish(value(k));
        case GltfSampler::Interpolation::linear: {
            if (!rotation) return glm::mix(value(k), value(k + 1), u);
            // Keys normalized first (some files store them slightly off unit length), then slerp.
            auto q = [&](std::size_t i) {
                const glm::dvec4 v = glm::normalize(value(i));
                return glm::dquat(v.w, v.x, v.y, v.z);
            };
            const glm::dquat r = glm::slerp(q(k), q(k + 1), u);
            return finish({r.x, r.y, r.z, r.w});
        }
        case GltfSampler::Interpolation::cubicspline: {
            // glTF 2.0 Appendix C: p(u) = (2u^3 - 3u^2 + 1) v_k + (u^3 - 2u^2 + u) d b_k
            //                          + (-2u^3 + 3u^2) v_k+1 + (u^3 - u^2) d a_k+1
            const glm::dvec4 vk(s.values[3 * k + 1]), bk(s.values[3 * k + 2]), vk1(s.values[3 * (k + 1) + 1]),
                ak1(s.values[3 * (k + 1)]);
            const double u2 = u * u, u3 = u2 * u;
            return finish((2 * u3 - 3 * u2 + 1) * vk + (u3 - 2 * u2 + u) * d * bk + (-2 * u3 + 3 * u2) * vk1 + (u3 - u2) * d * ak1);
        }
    }
    return finish(value(k));
}

Result<GltfModel> GltfModel::load_from_memory(std::span<const std::uint8_t> bytes, const std::string& base_dir,
                                             const std::string& origin) {
    tg::Model m;
    tg::TinyGLTF loader;
    std::string err, warn;
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (bytes.size() > 0x7fffffff) return Error{origin + ": too large"};
    const bool ok = binary ? loader.LoadBinaryFromMemory(&m, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), base_dir)
                           : loader.LoadASCIIFromString(&m, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                                        static_cast<unsigned>(bytes.size()), base_dir);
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
    std::ifstream in(path, std::ios::binary);
    if (!in) return Error{path + ": cannot open (" + std::strerror(errno) + ")"};
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
    return load_from_memory(bytes, std::filesystem::path(path).parent_path().string(), path);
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

Result<int> GltfModel::find_animation(const std::string& name) const {
    if (animations.empty()) return Error{"the model has no animations"};
    if (name.empty()) return 0;
    std::string names;
    for (std::size_t i = 0; i < animations.size(); ++i) {
        if (animations[i].name == name) return static_cast<int>(i);
        names += (names.empty() ? "" : ", ") + (animations[i].name.empty() ? "(unnamed)" : animations[i].name);
    }
    return Error{"no clip '" + name + "'; the model has: " + names};
}

std::vector<glm::dmat4> GltfModel::global_matrices(int animation, double t) const {
    std::vector<glm::dvec3> tr(nodes.size()), sc(nodes.size());
    std::vector<glm::dquat> rot(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        tr[i] = nodes[i].translation;
        rot[i] = nodes[i].rotation;
        sc[i] = nodes[i].scale;
    }
    std::vector<bool> animated(nodes.size(), false);
    if (animation >= 0 && static_cast<std::size_t>(animation) < animations.size()) {
        const GltfAnimation& a = animations[static_cast<std::size_t>(animation)];
        for (const GltfChannel& c : a.channels) {
            const auto n = static_cast<std::size_t>(c.node);
            const GltfSampler& s = a.samplers[static_cast<std::size_t>(c.sampler)];
            if (c.path == GltfChannel::Path::weights) continue;
            const glm::dvec4 v = sample(s, t, c.path == GltfChannel::Path::rotation);
            animated[n] = true;
            if (c.path == GltfChannel::Path::translation) tr[n] = glm::dvec3(v);
            else if (c.path == GltfChannel::Path::scale) sc[n] = glm::dvec3(v);
            else rot[n] = glm::dquat(v.w, v.x, v.y, v.z);
        }
    }
    std::vector<glm::dmat4> local(nodes.size()), global(nodes.size(), glm::dmat4(1.0));
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i].matrix && !animated[i]) {
            local[i] = *nodes[i].matrix;
        } else {
            local[i] = glm::translate(glm::dmat4(1.0), tr[i]) * glm::mat4_cast(rot[i]) * glm::scale(glm::dmat4(1.0), sc[i]);
        }
    }
    // Parents before children: walk from the roots of every tree.
    std::vector<int> stack;
    for (std::size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].parent < 0) stack.push_back(static_cast<int>(i));
    while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        const auto u = static_cast<std::size_t>(i);
        global[u] = nodes[u].parent < 0 ? local[u] : global[static_cast<std::size_t>(nodes[u].parent)] * local[u];
        for (int c : nodes[u].children) stack.push_back(c);
    }
    return global;
}

std::vector<glm::mat4> GltfModel::joint_matrices(int skin, const std::vector<glm::dmat4>& globals) const {
    const GltfSkin& s = skins[static_cast<std::size_t>(skin)];
    std::vector<glm::mat4> out(s.joints.size());
    for (std::size_t j = 0; j < s.joints.size(); ++j)
        out[j] = glm::mat4(globals[static_cast<std::size_t>(s.joints[j])] * glm::dmat4(s.inverse_bind[j]));
    return out;
}

std::vector<PosedPrimitive> GltfModel::pose_skinned(int animation, double t, SkinningMethod method) const {
    const auto globals = global_matrices(animation, t);
    std::vector<PosedPrimitive> out;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const GltfNode& n = nodes[i];
        if (n.mesh < 0 || n.skin < 0) continue;
        const auto joints = joint_matrices(n.skin, globals);
        const GltfMesh& mesh = meshes[static_cast<std::size_t>(n.mesh)];
        for (std::size_t k = 0; k < mesh.primitives.size(); ++k) {
            if (!mesh.primitives[k].skinned()) continue;
            PosedPrimitive p;
            p.name = mesh.name.empty() ? (n.name.empty() ? "mesh " + std::to_string(n.mesh) : n.name) : mesh.name;
            if (mesh.primitives.size() > 1) p.name += "#" + std::to_string(k);
            p.node = static_cast<int>(i);
            p.mesh = n.mesh;
            p.primitive = static_cast<int>(k);
            skin(mesh.primitives[k].skin, joints, method, p.vertices);
            out.push_back(std::move(p));
        }
    }
    return out;
}

}  // namespace vergence::runtime
