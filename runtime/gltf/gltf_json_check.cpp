#include "runtime/gltf/gltf_json_check.h"

#include <cstdint>
#include <functional>
#include <limits>

#include <nlohmann/json.hpp>

namespace vergence::runtime {
namespace {

using Json = nlohmann::json;

constexpr std::int64_t kAny = std::numeric_limits<std::int64_t>::max();
constexpr std::int64_t kMaxIndex = std::numeric_limits<std::int32_t>::max();  // tinygltf keeps indices in an int

// The value as written, shortened: what the error repeats.
std::string written(const Json& v) {
    std::string s = v.dump();
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
}

bool whole_in(const Json& v, std::int64_t lo, std::int64_t hi, std::int64_t step) {
    if (!v.is_number_integer()) return false;  // 4.0 is a float to the parser, as to glTF-Validator
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(kAny)) return false;
    const auto x = v.get<std::int64_t>();
    return x >= lo && x <= hi && x % step == 0;
}

class Checker {
public:
    explicit Checker(std::string origin) : origin_(std::move(origin)) {}

    Error error(const std::string& where, const std::string& what) const {
        return Error{origin_ + ": " + (where.empty() ? "" : where + ": ") + what};
    }

    // An optional whole number from lo to hi in steps of `step`; `rule` says so in words.
    Status whole(const Json& o, const char* key, const std::string& where, std::int64_t lo, std::int64_t hi,
                 const std::string& rule, std::int64_t step = 1) const {
        const auto it = o.find(key);
        if (it == o.end() || whole_in(*it, lo, hi, step)) return {};
        return error(where, std::string(key) + " " + written(*it) + " is not " + rule);
    }
    Status index(const Json& o, const char* key, const std::string& where) const {
        return whole(o, key, where, 0, kMaxIndex, kIndexRule);
    }
    // An optional array of indices (children, joints, a scene's nodes).
    Status indices(const Json& o, const char* key, const std::string& where) const {
        const auto it = o.find(key);
        if (it == o.end()) return {};
        if (!it->is_array()) return error(where, std::string(key) + " " + written(*it) + " is not an array of indices");
        for (std::size_t i = 0; i < it->size(); ++i)
            if (!whole_in((*it)[i], 0, kMaxIndex, 1))
                return error(where, std::string(key) + " element " + std::to_string(i) + " " + written((*it)[i]) +
                                        " is not " + kIndexRule);
        return {};
    }
    // Every value of an optional object is an index (a primitive's attributes, a morph target).
    Status index_values(const Json& o, const char* key, const std::string& where) const {
        const auto it = o.find(key);
        if (it == o.end()) return {};
        if (!it->is_object()) return error(where, std::string(key) + " " + written(*it) + " is not an object");
        for (const auto& [name, v] : it->items())
            if (!whole_in(v, 0, kMaxIndex, 1))
                return error(where, std::string(key) + " " + name + " " + written(v) + " is not " + kIndexRule);
        return {};
    }
    // An optional array of `n` numbers (any count when n is 0), each from lo to hi.
    Status numbers(const Json& o, const char* key, const std::string& where, std::size_t n, double lo, double hi,
                   const std::string& rule) const {
        const auto it = o.find(key);
        if (it == o.end()) return {};
        bool ok = it->is_array() && (n == 0 || it->size() == n);
        for (std::size_t i = 0; ok && i < it->size(); ++i) {
            const Json& x = (*it)[i];
            ok = x.is_number() && x.get<double>() >= lo && x.get<double>() <= hi;
        }
        if (ok) return {};
        return error(where, std::string(key) + " " + written(*it) + " is not " + rule);
    }
    // Each object of the optional array o[key], named "<singular> i" (after `where`).
    Status each(const Json& o, const char* key, const std::string& where, const std::string& singular,
                const std::function<Status(const Json&, const std::string&)>& f) const {
        const auto it = o.find(key);
        if (it == o.end()) return {};
        if (!it->is_array()) return error(where, std::string(key) + " is not an array");
        for (std::size_t i = 0; i < it->size(); ++i) {
            const std::string name = (where.empty() ? "" : where + " ") + singular + " " + std::to_string(i);
            if (!(*it)[i].is_object()) return error(name, "is not a JSON object");
            if (Status s = f((*it)[i], name); !s) return s;
        }
        return {};
    }
    // The optional object o[key], checked by f under the name "<where> <key>".
    Status member(const Json& o, const char* key, const std::string& where,
                  const std::function<Status(const Json&, const std::string&)>& f) const {
        const auto it = o.find(key);
        if (it == o.end()) return {};
        const std::string name = where + " " + key;
        if (!it->is_object()) return error(name, "is not a JSON object");
        return f(*it, name);
    }

    static constexpr const char* kIndexRule = "an index (a whole number from 0 to 2147483647)";

private:
    std::string origin_;
};

// The `and_then` of Status: the first error of a sequence of checks.
template <class... F>
Status first_error(F&&... checks) {
    Status s;
    ((s.ok() ? (void)(s = checks()) : (void)0), ...);
    return s;
}

}  // namespace

Status check_gltf_json(std::string_view text, const std::string& origin) {
    const Json doc = Json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (doc.is_discarded() || !doc.is_object()) return {};  // tinygltf's parse says what is wrong
    const Checker c(origin);
    const double kAnyNumber = std::numeric_limits<double>::max();
    const std::string from0 = "a whole number from 0", from1 = "a whole number from 1";
    auto view = [&](const Json& o, const std::string& w) {
        return first_error([&] { return c.index(o, "buffer", w); },
                           [&] { return c.whole(o, "byteOffset", w, 0, kAny, from0); },
                           [&] { return c.whole(o, "byteLength", w, 1, kAny, from1); },
                           [&] { return c.whole(o, "byteStride", w, 4, 252, "a multiple of 4 from 4 to 252", 4); });
    };
    auto sparse_part = [&](const Json& o, const std::string& w) {
        return first_error([&] { return c.index(o, "bufferView", w); },
                           [&] { return c.whole(o, "byteOffset", w, 0, kAny, from0); },
                           [&] {
                               const auto t = o.find("componentType");
                               if (t == o.end() || (t->is_number_integer() && (*t == 5121 || *t == 5123 || *t == 5125)))
                                   return Status{};
                               return Status{c.error(
                                   w, "componentType " + written(*t) +
                                          " is not 5121, 5123 or 5125 (UNSIGNED_BYTE, UNSIGNED_SHORT, UNSIGNED_INT)")};
                           });
    };
    auto accessor = [&](const Json& o, const std::string& w) {
        return first_error([&] { return c.index(o, "bufferView", w); },
                           [&] { return c.whole(o, "byteOffset", w, 0, kAny, from0); },
                           [&] { return c.whole(o, "count", w, 1, kAny, from1); },
                           [&] {
                               return c.member(o, "sparse", w, [&](const Json& s, const std::string& sw) {
                                   return first_error([&] { return c.whole(s, "count", sw, 1, kAny, from1); },
                                                      [&] { return c.member(s, "indices", sw, sparse_part); },
                                                      [&] { return c.member(s, "values", sw, sparse_part); });
                               });
                           });
    };
    auto node = [&](const Json& o, const std::string& w) {
        return first_error(
            [&] { return c.index(o, "camera", w); }, [&] { return c.index(o, "mesh", w); },
            [&] { return c.index(o, "skin", w); }, [&] { return c.indices(o, "children", w); },
            [&] { return c.numbers(o, "translation", w, 3, -kAnyNumber, kAnyNumber, "3 numbers"); },
            [&] {
                return c.numbers(o, "rotation", w, 4, -1, 1, "4 numbers from -1 to 1 (a unit quaternion x, y, z, w)");
            },
            [&] { return c.numbers(o, "scale", w, 3, -kAnyNumber, kAnyNumber, "3 numbers"); },
            [&] {
                return c.numbers(o, "matrix", w, 16, -kAnyNumber, kAnyNumber, "16 numbers (a column-major 4x4 matrix)");
            },
            [&] { return c.numbers(o, "weights", w, 0, -kAnyNumber, kAnyNumber, "an array of numbers"); });
    };
    auto primitive = [&](const Json& o, const std::string& w) {
        return first_error(
            [&] { return c.index(o, "indices", w); }, [&] { return c.index(o, "material", w); },
            [&] { return c.whole(o, "mode", w, 0, 6, "a primitive mode from 0 to 6"); },
            [&] { return c.index_values(o, "attributes", w); },
            [&] {
                return c.each(o, "targets", w, "target", [&](const Json& t, const std::string& tw) {
                    for (const auto& [name, v] : t.items())
                        if (!whole_in(v, 0, kMaxIndex, 1))
                            return Status{c.error(tw, name + " " + written(v) + " is not " + Checker::kIndexRule)};
                    return Status{};
                });
            });
    };
    auto mesh = [&](const Json& o, const std::string& w) {
        return first_error(
            [&] { return c.numbers(o, "weights", w, 0, -kAnyNumber, kAnyNumber, "an array of numbers"); },
            [&] { return c.each(o, "primitives", w, "primitive", primitive); });
    };
    auto skin = [&](const Json& o, const std::string& w) {
        return first_error([&] { return c.index(o, "inverseBindMatrices", w); },
                           [&] { return c.index(o, "skeleton", w); }, [&] { return c.indices(o, "joints", w); });
    };
    auto animation = [&](const Json& o, const std::string& w) {
        return first_error(
            [&] {
                return c.each(o, "channels", w, "channel", [&](const Json& ch, const std::string& cw) {
                    return first_error([&] { return c.index(ch, "sampler", cw); },
                                       [&] {
                                           return c.member(ch, "target", cw, [&](const Json& t, const std::string& tw) {
                                               return c.index(t, "node", tw);
                                           });
                                       });
                });
            },
            [&] {
                return c.each(o, "samplers", w, "sampler", [&](const Json& s, const std::string& sw) {
                    return first_error([&] { return c.index(s, "input", sw); },
                                       [&] { return c.index(s, "output", sw); });
                });
            });
    };
    auto material = [&](const Json& o, const std::string& w) {
        return c.member(o, "pbrMetallicRoughness", w, [&](const Json& p, const std::string& pw) {
            return first_error(
                [&] { return c.numbers(p, "baseColorFactor", pw, 4, 0.0, 1.0, "4 numbers from 0 to 1"); },
                [&] {
                    return c.member(p, "baseColorTexture", pw, [&](const Json& t, const std::string& tw) {
                        return first_error([&] { return c.index(t, "index", tw); },
                                           [&] { return c.whole(t, "texCoord", tw, 0, kMaxIndex, from0); });
                    });
                });
        });
    };
    return first_error(
        [&] { return c.index(doc, "scene", ""); },
        [&] {
            return c.each(doc, "scenes", "", "scene",
                          [&](const Json& o, const std::string& w) { return c.indices(o, "nodes", w); });
        },
        [&] { return c.each(doc, "nodes", "", "node", node); }, [&] { return c.each(doc, "meshes", "", "mesh", mesh); },
        [&] { return c.each(doc, "accessors", "", "accessor", accessor); },
        [&] { return c.each(doc, "bufferViews", "", "bufferView", view); },
        [&] {
            return c.each(doc, "buffers", "", "buffer", [&](const Json& o, const std::string& w) {
                return c.whole(o, "byteLength", w, 1, kAny, from1);
            });
        },
        [&] { return c.each(doc, "skins", "", "skin", skin); },
        [&] { return c.each(doc, "animations", "", "animation", animation); },
        [&] { return c.each(doc, "materials", "", "material", material); },
        [&] {
            return c.each(doc, "textures", "", "texture", [&](const Json& o, const std::string& w) {
                return first_error([&] { return c.index(o, "source", w); }, [&] { return c.index(o, "sampler", w); });
            });
        },
        [&] {
            return c.each(doc, "images", "", "image",
                          [&](const Json& o, const std::string& w) { return c.index(o, "bufferView", w); });
        });
}

}  // namespace vergence::runtime
