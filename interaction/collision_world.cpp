#include "interaction/collision_world.h"

#include <algorithm>
#include <map>
#include <unordered_map>

#include <BulletCollision/Gimpact/btGImpactCollisionAlgorithm.h>
#include <BulletCollision/Gimpact/btGImpactShape.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_access.hpp>

#include "interaction/bullet_world.h"

namespace vergence::interaction {
namespace {

// A world matrix as Bullet's rigid transform plus the scale along each axis (no shear).
void decompose(const glm::dmat4& m, btTransform& t, glm::dvec3& scale) {
    glm::dmat3 r(m);
    for (int i = 0; i < 3; ++i) {
        scale[i] = glm::length(r[i]);
        if (scale[i] > 0) r[i] /= scale[i];
    }
    btMatrix3x3 basis(static_cast<btScalar>(r[0][0]), static_cast<btScalar>(r[1][0]), static_cast<btScalar>(r[2][0]),
                      static_cast<btScalar>(r[0][1]), static_cast<btScalar>(r[1][1]), static_cast<btScalar>(r[2][1]),
                      static_cast<btScalar>(r[0][2]), static_cast<btScalar>(r[1][2]), static_cast<btScalar>(r[2][2]));
    t.setBasis(basis);
    t.setOrigin(bt(glm::dvec3(m[3])));
}

struct ContactSeen final : btCollisionWorld::ContactResultCallback {
    bool contact = false;
    btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int,
                             const btCollisionObjectWrapper*, int, int) override {
        if (cp.getDistance() <= 0) contact = true;  // touching or overlapping
        return 0;
    }
};

}  // namespace

std::string_view collision_kind_name(CollisionEvent::Kind k) {
    switch (k) {
        case CollisionEvent::Kind::entry: return "entry";
        case CollisionEvent::Kind::exit: return "exit";
        case CollisionEvent::Kind::movement: return "movement";
    }
    return "?";
}

struct CollisionWorld::Impl : BulletWorld {
    struct Body {
        std::string name;
        const runtime::Shape* shape = nullptr;  // null for a volume
        CollisionPrecision precision = CollisionPrecision::box;
        std::vector<btScalar> vertices;
        std::vector<int> indices;
        std::unique_ptr<btTriangleIndexVertexArray> array;
        std::unique_ptr<btCollisionShape> collision_shape;
        std::unique_ptr<btCollisionObject> object;
        glm::dmat4 world{1.0};
        glm::dvec3 offset{0.0};  // the bounds' centre in the shape's frame
        bool present = false, moved = false;
        glm::dvec3 scale{1.0};
    };
    std::vector<std::unique_ptr<Body>> bodies;
    std::map<std::pair<std::size_t, std::size_t>, bool> contact;  // by body index pair (i < j)
    std::vector<runtime::DrawItem> items;
    std::unordered_map<const runtime::Shape*, const runtime::DrawItem*> item_of;

    btGImpactCollisionAlgorithm::CreateFunc gimpact;
    Impl() {
        btGImpactCollisionAlgorithm::registerAlgorithm(&dispatcher);
        // contactPairTest asks for closest-point algorithms: GImpact registers only for
        // contacts, so register it there too.
        for (int i = 0; i < MAX_BROADPHASE_COLLISION_TYPES; ++i) {
            dispatcher.registerClosestPointsCreateFunc(GIMPACT_SHAPE_PROXYTYPE, i, &gimpact);
            dispatcher.registerClosestPointsCreateFunc(i, GIMPACT_SHAPE_PROXYTYPE, &gimpact);
        }
    }

    // The shape's collision volume at a scale (bounds kinds in the shape's frame, centred on
    // its box's centre; geometry its triangles).
    void make_shape(Body& b, const glm::dvec3& scale) {
        b.collision_shape.reset();  // before the arrays it may point into
        b.array.reset();
        const runtime::Shape& s = *b.shape;
        const runtime::Aabb box = s.local_box();
        const glm::dvec3 h = box.size() * 0.5 * scale;
        b.offset = box.centre();
        switch (b.precision) {
            case CollisionPrecision::sphere:
                b.collision_shape = std::make_unique<btSphereShape>(
                    static_cast<btScalar>(s.local_sphere().radius * std::max({scale.x, scale.y, scale.z})));
                b.offset = s.local_sphere().centre;
                break;
            case CollisionPrecision::box: {
                auto shape = std::make_unique<btBoxShape>(bt(h));
                shape->setMargin(0);  // the box itself, not a rounded one
                b.collision_shape = std::move(shape);
                break;
            }
            case CollisionPrecision::capsule: {
                const double r = std::max(h.x, h.z);
                b.collision_shape = std::make_unique<btCapsuleShape>(
                    static_cast<btScalar>(r), static_cast<btScalar>(std::max(0.0, 2 * h.y - 2 * r)));
                break;
            }
            case CollisionPrecision::geometry: {
                const runtime::Mesh& m = *s.mesh();
                b.offset = glm::dvec3(0.0);
                b.vertices.clear();
                for (const runtime::Vertex& v : m.vertices)
                    for (int k = 0; k < 3; ++k) b.vertices.push_back(static_cast<btScalar>(v.position[k] * scale[k]));
                b.indices.assign(m.indices.begin(), m.indices.end());
                b.array = triangle_array(b.indices, b.vertices);
                auto g = std::make_unique<btGImpactMeshShape>(b.array.get());
                g->setMargin(0);
                g->updateBound();
                b.collision_shape = std::move(g);
                break;
            }
        }
        b.scale = scale;
        b.object->setCollisionShape(b.collision_shape.get());
    }
};

CollisionWorld::CollisionWorld() : impl_(std::make_unique<Impl>()) {}

CollisionWorld::~CollisionWorld() = default;

void CollisionWorld::arm(const runtime::Shape* shape, CollisionPrecision precision) {
    auto b = std::make_unique<Impl::Body>();
    b->name = shape->name();
    b->shape = shape;
    b->precision = precision;
    b->object = std::make_unique<btCollisionObject>();
    b->scale = glm::dvec3(-1.0);  // made on the first step, at its scale
    impl_->bodies.push_back(std::move(b));
}

void CollisionWorld::add_volume(const std::string& name, const glm::dvec3& centre, const glm::dvec3& half_extents) {
    auto b = std::make_unique<Impl::Body>();
    b->name = name;
    auto box = std::make_unique<btBoxShape>(bt(half_extents));
    box->setMargin(0);
    b->collision_shape = std::move(box);
    b->object = std::make_unique<btCollisionObject>();
    b->object->setCollisionShape(b->collision_shape.get());
    btTransform t;
    t.setIdentity();
    t.setOrigin(bt(centre));
    b->object->setWorldTransform(t);
    b->present = true;
    impl_->bodies.push_back(std::move(b));
}

std::vector<CollisionEvent> CollisionWorld::step(runtime::Scene& scene, std::int64_t step_index) {
    Impl& im = *impl_;
    scene.collect(im.items);
    im.item_of.clear();
    for (const auto& it : im.items) im.item_of[it.shape] = &it;
    for (auto& b : im.bodies) {
        if (!b->shape) continue;
        const auto found = im.item_of.find(b->shape);
        const runtime::DrawItem* item = found == im.item_of.end() ? nullptr : found->second;
        b->present = item != nullptr;
        if (!b->present) continue;
        btTransform t;
        glm::dvec3 scale;
        decompose(item->world, t, scale);
        if (glm::length(scale - b->scale) > 1e-12) im.make_shape(*b, scale);
        // The volume's centre: the bounds' centre carried by the shape's world matrix.
        t.setOrigin(bt(glm::dvec3(item->world * glm::dvec4(b->offset, 1.0))));
        b->moved = item->world != b->world;
        b->world = item->world;
        b->object->setWorldTransform(t);  // the objects need no broad phase: pairs come from the sweep below
    }
    // Candidate pairs from the bodies' boxes as they are now (sort and sweep along x): only
    // pairs whose boxes overlap can touch, and only those get the narrow-phase test. The
    // boxes come from the current transforms, not from the broad phase's cached pairs.
    struct Span {
        std::size_t body;
        btVector3 lo, hi;
    };
    std::vector<Span> spans;
    for (std::size_t i = 0; i < im.bodies.size(); ++i) {
        const Impl::Body& b = *im.bodies[i];
        if (!b.present) continue;
        Span sp{i, {}, {}};
        b.collision_shape->getAabb(b.object->getWorldTransform(), sp.lo, sp.hi);
        spans.push_back(sp);
    }
    std::sort(spans.begin(), spans.end(), [](const Span& x, const Span& y) { return x.lo.x() < y.lo.x(); });
    std::map<std::pair<std::size_t, std::size_t>, bool> now_contact;
    for (std::size_t p = 0; p < spans.size(); ++p)
        for (std::size_t q = p + 1; q < spans.size() && spans[q].lo.x() <= spans[p].hi.x(); ++q) {
            const Span &x = spans[p], &y = spans[q];
            if (x.lo.y() > y.hi.y() || y.lo.y() > x.hi.y() || x.lo.z() > y.hi.z() || y.lo.z() > x.hi.z()) continue;
            const std::size_t i = std::min(x.body, y.body), j = std::max(x.body, y.body);
            Impl::Body &a = *im.bodies[i], &b = *im.bodies[j];
            if (!a.shape && !b.shape) continue;  // two volumes
            ContactSeen cb;
            im.world.contactPairTest(a.object.get(), b.object.get(), cb);  // a fresh narrow-phase test
            if (cb.contact) now_contact[{i, j}] = true;
        }
    // Events in pair order: entries and movement for the pairs touching now, exits for the
    // pairs that touched before and do not now.
    std::vector<CollisionEvent> events;
    std::map<std::pair<std::size_t, std::size_t>, bool> all = im.contact;
    for (const auto& [pair, c] : now_contact) all.emplace(pair, false);  // new pairs: not touching before
    for (const auto& [pair, before] : all) {
        const bool now = now_contact.count(pair) != 0;
        const Impl::Body &a = *im.bodies[pair.first], &b = *im.bodies[pair.second];
        if (now && !before) events.push_back({CollisionEvent::Kind::entry, a.name, b.name, step_index});
        else if (!now && before) events.push_back({CollisionEvent::Kind::exit, a.name, b.name, step_index});
        else if (now && (a.moved || b.moved))
            events.push_back({CollisionEvent::Kind::movement, a.name, b.name, step_index});
    }
    im.contact = std::move(now_contact);
    return events;
}

bool CollisionWorld::in_contact(const std::string& a, const std::string& b) const {
    for (const auto& [pair, c] : impl_->contact) {
        const auto& x = impl_->bodies[pair.first]->name;
        const auto& y = impl_->bodies[pair.second]->name;
        if (c && ((x == a && y == b) || (x == b && y == a))) return true;
    }
    return false;
}

}  // namespace vergence::interaction
