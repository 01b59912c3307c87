#include "interaction/pick_world.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "interaction/bullet_world.h"

namespace vergence::interaction {
namespace {

btTransform rigid(const glm::dmat4& m) {
    // Bullet's transforms are rigid; a scaled shape's scale goes into its mesh's vertices.
    btTransform t;
    t.setIdentity();
    t.setOrigin(bt(glm::dvec3(m[3])));
    return t;
}

// One mirrored shape: its vertices in world orientation and scale relative to its origin
// (Bullet objects carry only a translation here, so any matrix works), its triangles, the
// BVH over them.
struct Entry {
    const runtime::Shape* shape = nullptr;
    std::shared_ptr<const runtime::Mesh> mesh;
    glm::dmat4 world{1.0};
    std::uint64_t mesh_revision = 0, deformed_revision = 0;
    bool dirty = false;  // vertices changed: refit before the next pick
    std::vector<btScalar> vertices;
    std::vector<int> indices;
    std::unique_ptr<btTriangleIndexVertexArray> array;
    std::unique_ptr<btBvhTriangleMeshShape> bvh;
    std::unique_ptr<btCollisionObject> object;
    bool seen = false;
};

void fill_vertices(Entry& e) {
    const glm::dmat4& m = e.world;
    const glm::dvec3 origin(m[3]);
    const std::vector<glm::vec3>* deformed = e.shape->deformed();
    const std::size_t n = deformed ? deformed->size() : e.mesh->vertices.size();
    e.vertices.resize(n * 3);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 p(deformed ? (*deformed)[i] : e.mesh->vertices[i].position);
        const glm::dvec3 w = glm::dvec3(m * glm::dvec4(p, 1.0)) - origin;
        e.vertices[3 * i] = static_cast<btScalar>(w.x);
        e.vertices[3 * i + 1] = static_cast<btScalar>(w.y);
        e.vertices[3 * i + 2] = static_cast<btScalar>(w.z);
    }
}

void local_box(const Entry& e, btVector3& lo, btVector3& hi) {
    lo = btVector3(BT_LARGE_FLOAT, BT_LARGE_FLOAT, BT_LARGE_FLOAT);
    hi = -lo;
    for (std::size_t i = 0; i + 2 < e.vertices.size(); i += 3) {
        const btVector3 v(e.vertices[i], e.vertices[i + 1], e.vertices[i + 2]);
        lo.setMin(v);
        hi.setMax(v);
    }
    const btVector3 pad(1e-4f, 1e-4f, 1e-4f);
    lo -= pad;
    hi += pad;
}

// Collects the hits that count (on a pickable layer; single-sided faces only from the
// front), with their triangles. For the nearest only, it returns each accepted hit's
// fraction, so Bullet stops looking beyond it.
struct Hits final : btCollisionWorld::RayResultCallback {
    struct Hit {
        const Entry* entry;
        int triangle;
        glm::dvec3 normal;  // the face's geometric normal, unit
        bool back;
    };
    glm::dvec3 dir;
    const PickOptions& o;
    std::vector<Hit> hits;
    Hits(const glm::dvec3& d, const PickOptions& opts) : dir(d), o(opts) {}
    btScalar addSingleResult(btCollisionWorld::LocalRayResult& r, bool) override {
        const Entry& e = *static_cast<const Entry*>(r.m_collisionObject->getUserPointer());
        const int tri = r.m_localShapeInfo ? r.m_localShapeInfo->m_triangleIndex : -1;
        if (!(e.shape->layers() & o.layers) || tri < 0) return m_closestHitFraction;
        const auto i = static_cast<std::size_t>(tri) * 3;
        auto vertex = [&](int k) {
            const auto v = static_cast<std::size_t>(e.indices[i + static_cast<std::size_t>(k)]) * 3;
            return glm::dvec3(e.vertices[v], e.vertices[v + 1], e.vertices[v + 2]);
        };
        const glm::dvec3 a = vertex(0), b = vertex(1), c = vertex(2);
        glm::dvec3 n = glm::cross(b - a, c - a);
        const double nl = glm::length(n);
        if (!(nl > 0)) return m_closestHitFraction;
        n /= nl;
        const bool back = glm::dot(n, dir) > 0;
        if (back && !o.both_sides && !e.shape->material().two_sided) return m_closestHitFraction;
        hits.push_back({&e, tri, n, back});
        if (!o.all) m_closestHitFraction = std::min(m_closestHitFraction, r.m_hitFraction);
        return m_closestHitFraction;
    }
};

// The closest hit the capsule moves into: contacts it slides along or moves away from (a
// wall it is touching, beside its path) do not stop it.
struct IntoSurface final : btCollisionWorld::ConvexResultCallback {
    btVector3 direction;
    btVector3 normal{0, 0, 0};
    explicit IntoSurface(const btVector3& d) : direction(d.normalized()) {}
    btScalar addSingleResult(btCollisionWorld::LocalConvexResult& r, bool normal_in_world) override {
        btVector3 n = normal_in_world ? r.m_hitNormalLocal
                                      : r.m_hitCollisionObject->getWorldTransform().getBasis() * r.m_hitNormalLocal;
        if (n.dot(direction) > 0) n = -n;  // facing the capsule
        if (n.dot(direction) > -1e-4) return m_closestHitFraction;  // parallel: not in the way
        if (r.m_hitFraction < m_closestHitFraction) {
            m_closestHitFraction = r.m_hitFraction;
            normal = n;
        }
        return m_closestHitFraction;
    }
};

}  // namespace

struct PickWorld::Impl : BulletWorld {
    std::unordered_map<const runtime::Shape*, std::unique_ptr<Entry>> entries;
    std::vector<runtime::DrawItem> items;
    std::vector<Entry*> dirty;  // moved or deformed since their last refit
    std::uint64_t rebuilds = 0, refits = 0;

    void refit_dirty(std::uint32_t layers) {
        std::vector<Entry*> keep;
        for (Entry* e : dirty) {
            if (!e->dirty) continue;
            if (e->shape->layers() & layers) refit(*e);
            else keep.push_back(e);
        }
        dirty = std::move(keep);
    }

    void build(Entry& e) {
        if (e.object) world.removeCollisionObject(e.object.get());
        fill_vertices(e);
        e.indices.assign(e.mesh->indices.begin(), e.mesh->indices.end());
        e.array = triangle_array(e.indices, e.vertices);
        e.bvh = std::make_unique<btBvhTriangleMeshShape>(e.array.get(), true);
        e.bvh->setMargin(0);  // the triangles themselves (sweeps stop at them, not 4 cm before)
        e.object = std::make_unique<btCollisionObject>();
        e.object->setCollisionShape(e.bvh.get());
        e.object->setWorldTransform(rigid(e.world));
        e.object->setUserPointer(&e);
        world.addCollisionObject(e.object.get());
        e.dirty = false;
        ++rebuilds;
    }

    void refit(Entry& e) {
        fill_vertices(e);
        btVector3 lo, hi;
        local_box(e, lo, hi);
        e.bvh->refitTree(lo, hi);
        world.updateSingleAabb(e.object.get());
        e.dirty = false;
        ++refits;
    }
};

PickWorld::PickWorld() : impl_(std::make_unique<Impl>()) {}

PickWorld::~PickWorld() {
    for (auto& [_, e] : impl_->entries)
        if (e->object) impl_->world.removeCollisionObject(e->object.get());
}

void PickWorld::sync(runtime::Scene& scene) {
    Impl& im = *impl_;
    const std::uint64_t built = im.rebuilds;
    scene.collect(im.items);
    for (auto& [_, e] : im.entries) e->seen = false;
    for (const runtime::DrawItem& item : im.items) {
        if (item.shape->layers() == 0) continue;  // on no layer: neither picked nor in the way
        auto& slot = im.entries[item.shape];
        const bool fresh = !slot;
        if (fresh) {
            slot = std::make_unique<Entry>();
            slot->shape = item.shape;
        }
        Entry& e = *slot;
        e.seen = true;
        const auto& mesh = item.shape->mesh();
        const bool moved = e.world != item.world;
        const bool new_mesh = e.mesh != mesh || (e.object && e.indices.size() != mesh->indices.size());
        const bool deformed =
            e.mesh_revision != mesh->revision || e.deformed_revision != item.shape->deformed_revision();
        e.world = item.world;
        e.mesh_revision = mesh->revision;
        e.deformed_revision = item.shape->deformed_revision();
        if (fresh || new_mesh) {
            e.mesh = mesh;
            im.build(e);
            continue;
        }
        // The mirror's vertices carry the shape's rotation and scale: a move or a deformation
        // refits the BVH (lazily, when a pick needs it); the triangles stay.
        if ((moved || deformed) && !e.dirty) {
            e.dirty = true;
            im.dirty.push_back(&e);
        }
        if (moved) e.object->setWorldTransform(rigid(e.world));
    }
    // Shapes gone from the scene or switched off leave the mirror.
    bool removed = false;
    for (auto it = im.entries.begin(); it != im.entries.end();) {
        if (!it->second->seen) {
            std::erase(im.dirty, it->second.get());
            if (it->second->object) im.world.removeCollisionObject(it->second->object.get());
            it = im.entries.erase(it);
            removed = true;
        } else {
            ++it;
        }
    }
    // Objects inserted one by one leave the broadphase's tree unbalanced: rays then visit
    // more of it (measured: 1.37 times raw Bullet's ray cost). Rebuild it top down when the
    // set changed.
    if (im.rebuilds != built || removed) im.broadphase.optimize();
}

std::vector<PickHit> PickWorld::pick(const Ray& ray, const PickOptions& o) {
    Impl& im = *impl_;
    std::vector<PickHit> hits;
    const double len = glm::length(ray.direction);
    if (!(len > 0)) return hits;
    const glm::dvec3 dir = ray.direction / len;
    if (o.precision == PickOptions::Precision::bounds) {
        // Ray against each shape's bounding sphere (Java 3D's PickInfo with bounds).
        for (const auto& [shape, e] : im.entries) {
            if (!(shape->layers() & o.layers)) continue;
            const runtime::BoundingSphere s =
                runtime::transform_bounds(shape->local_box(), shape->local_sphere(), e->world).sphere;
            if (s.empty()) continue;
            const glm::dvec3 oc = ray.origin - s.centre;
            const double b = glm::dot(oc, dir), c = glm::dot(oc, oc) - s.radius * s.radius, disc = b * b - c;
            if (disc < 0) continue;
            double t = -b - std::sqrt(disc);
            if (t < 0) t = -b + std::sqrt(disc);  // inside the sphere: where it leaves
            if (t < 0 || t > o.max_distance) continue;
            PickHit h;
            h.shape = shape;
            h.node = shape->name();
            h.distance = t;
            h.point = ray.origin + t * dir;
            h.normal = glm::normalize(h.point - s.centre);
            hits.push_back(h);
        }
    } else {
        im.refit_dirty(o.layers);
        Hits cb(dir, o);
        const btVector3 from = bt(ray.origin), to = bt(ray.origin + dir * o.max_distance);
        im.world.rayTest(from, to, cb);
        for (const auto& h : cb.hits) {
            const Entry& e = *h.entry;
            const auto v = static_cast<std::size_t>(e.indices[static_cast<std::size_t>(h.triangle) * 3]) * 3;
            const glm::dvec3 a =
                glm::dvec3(e.vertices[v], e.vertices[v + 1], e.vertices[v + 2]) + glm::dvec3(e.world[3]);
            // The exact point on the triangle's plane (Bullet's fraction is single precision).
            const double t = glm::dot(a - ray.origin, h.normal) / glm::dot(dir, h.normal);
            PickHit p;
            p.shape = e.shape;
            p.node = e.shape->name();
            p.distance = t;
            p.point = ray.origin + t * dir;
            p.normal = h.normal;
            p.triangle = h.triangle;
            p.back_face = h.back;
            hits.push_back(p);
        }
    }
    std::sort(hits.begin(), hits.end(), [](const PickHit& x, const PickHit& y) {
        return x.distance != y.distance ? x.distance < y.distance : x.triangle < y.triangle;
    });
    // A ray through an edge or a vertex meets every triangle there: one hit per surface point.
    std::vector<PickHit> unique;
    for (const PickHit& h : hits) {
        const bool same = std::any_of(unique.begin(), unique.end(), [&](const PickHit& u) {
            return u.shape == h.shape && std::abs(u.distance - h.distance) <= 1e-9 * std::max(1.0, h.distance);
        });
        if (!same) unique.push_back(h);
    }
    hits = std::move(unique);
    if (!o.all && hits.size() > 1) hits.resize(1);
    return hits;
}

glm::dvec3 PickWorld::slide(const glm::dvec3& start, const glm::dvec3& motion, double radius, double height) {
    Impl& im = *impl_;
    im.refit_dirty(~0u);
    btCapsuleShape capsule(static_cast<btScalar>(radius), static_cast<btScalar>(height));
    const double skin = 1e-4 * std::max(1.0, radius);  // stay this far from what is met
    glm::dvec3 pos = start, remaining = motion;
    for (int bounce = 0; bounce < 3; ++bounce) {
        const double len = glm::length(remaining);
        if (len < 1e-12) break;
        btTransform from, to;
        from.setIdentity();
        to.setIdentity();
        from.setOrigin(bt(pos));
        to.setOrigin(bt(pos + remaining));
        IntoSurface cb(bt(remaining));
        im.world.convexSweepTest(&capsule, from, to, cb);
        if (!cb.hasHit()) {
            pos += remaining;
            break;
        }
        const glm::dvec3 dir = remaining / len;
        const double travel = std::max(0.0, static_cast<double>(cb.m_closestHitFraction) * len - skin);
        pos += dir * travel;
        const glm::dvec3 n(cb.normal.x(), cb.normal.y(), cb.normal.z());
        const glm::dvec3 left = remaining - dir * travel;
        remaining = left - glm::dot(left, n) * n;  // what is left, along the surface
    }
    return pos;
}

std::size_t PickWorld::objects() const { return impl_->entries.size(); }
std::uint64_t PickWorld::rebuilds() const { return impl_->rebuilds; }
std::uint64_t PickWorld::refits() const { return impl_->refits; }

Ray ray_from_pose(const glm::dvec3& position, const glm::dquat& orientation) {
    return {position, orientation * glm::dvec3(0, 0, -1)};
}

}  // namespace vergence::interaction
