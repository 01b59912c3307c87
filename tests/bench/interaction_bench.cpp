// Interaction benchmarks (docs/PERFORMANCE.md), one core:
//   rays       closest-hit rays into 10,000 static boxes plus a 50,000-triangle sphere:
//              Bullet by hand (a btBvhTriangleMeshShape per object, ClosestRayResultCallback,
//              its broadphase tree rebuilt top down as PickWorld's is; set
//              VERGENCE_BENCH_RAW_UNOPTIMIZED=1 to leave Bullet's as inserted) against
//              PickWorld::pick on the same scene, rays of the same length; rays per second
//              and the ratio
//   collision  one pass over 1,000 moving boxes: Bullet's performDiscreteCollisionDetection
//              against CollisionWorld::step (fresh narrow phase for the pairs whose boxes
//              overlap); milliseconds, median of 30 steps
//   skinned    the Fox (1,728 vertices) posed at a new time, then one pick: sync + refit +
//              ray, median of 100
#include <cstdio>
#include <cstdlib>
#include <random>

#include <btBulletCollisionCommon.h>
#include <glm/gtc/matrix_transform.hpp>

#include "base/clock.h"
#include "interaction/collision_world.h"
#include "interaction/pick_world.h"
#include "runtime/frame_stats.h"
#include "runtime/gltf/gltf_scene.h"
#include "runtime/scene/shapes.h"
#include "tests/support/process.h"

using namespace vergence;
using namespace vergence::runtime;

namespace {

double ms(Duration d) { return static_cast<double>(d) / 1e6; }

void rays() {
    Scene scene;
    auto box = std::make_shared<const Mesh>(make_box(0.4, 0.4, 0.4));
    std::vector<glm::dvec3> where;
    for (int i = 0; i < 100; ++i)
        for (int j = 0; j < 100; ++j) where.push_back({i * 2.0 - 100, 0, j * 2.0 - 100});
    for (std::size_t k = 0; k < where.size(); ++k)
        scene.root()
            .add(std::make_unique<Transform>("b", glm::translate(glm::dmat4(1.0), where[k])))
            ->add(std::make_unique<Shape>("box", box, Material{}));
    auto ball = std::make_shared<const Mesh>(make_sphere(10, 224, 112));
    scene.root()
        .add(std::make_unique<Transform>("s", glm::translate(glm::dmat4(1.0), glm::dvec3(0, 15, 0))))
        ->add(std::make_unique<Shape>("sphere", ball, Material{}));
    // Bullet by hand, the same triangles.
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btCollisionWorld world(&dispatcher, &broadphase, &config);
    std::vector<std::unique_ptr<btTriangleMesh>> meshes;
    std::vector<std::unique_ptr<btBvhTriangleMeshShape>> shapes;
    std::vector<std::unique_ptr<btCollisionObject>> objects;
    auto add = [&](const Mesh& m, const glm::dvec3& at) {
        auto tm = std::make_unique<btTriangleMesh>();
        for (std::size_t i = 0; i < m.indices.size(); i += 3) {
            auto v = [&](std::size_t k) {
                const auto& p = m.vertices[m.indices[i + k]].position;
                return btVector3(p.x, p.y, p.z);
            };
            tm->addTriangle(v(0), v(1), v(2));
        }
        auto shape = std::make_unique<btBvhTriangleMeshShape>(tm.get(), true);
        auto obj = std::make_unique<btCollisionObject>();
        obj->setCollisionShape(shape.get());
        btTransform t;
        t.setIdentity();
        t.setOrigin(btVector3(static_cast<btScalar>(at.x), static_cast<btScalar>(at.y), static_cast<btScalar>(at.z)));
        obj->setWorldTransform(t);
        world.addCollisionObject(obj.get());
        meshes.push_back(std::move(tm));
        shapes.push_back(std::move(shape));
        objects.push_back(std::move(obj));
    };
    for (const auto& w : where) add(*box, w);
    add(*ball, {0, 15, 0});
    world.updateAabbs();
    // The same top-down rebuild of the broadphase tree that PickWorld::sync does, so both
    // trace the same trees (without it Bullet's incrementally built tree costs about 1.3x).
    if (!std::getenv("VERGENCE_BENCH_RAW_UNOPTIMIZED")) broadphase.optimize();
    interaction::PickWorld pw;
    pw.sync(scene);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-100, 100);
    std::vector<interaction::Ray> rs;
    for (int i = 0; i < 20000; ++i)
        rs.push_back({{u(rng), 40, u(rng)}, glm::normalize(glm::dvec3(u(rng) * 0.002, -1, u(rng) * 0.002))});
    interaction::PickOptions opts;
    opts.max_distance = 1e4;  // the same ray length as Bullet's by hand
    SteadyClock clock;
    std::vector<double> raw_rates, ours_rates;
    std::size_t hits_raw = 0, hits_ours = 0;
    for (int run = 0; run < 5; ++run) {
        Time t0 = clock.now();
        for (const auto& r : rs) hits_ours += !pw.pick(r, opts).empty();
        ours_rates.push_back(rs.size() / to_seconds(clock.now() - t0));
        t0 = clock.now();
        for (const auto& r : rs) {
            const btVector3 from(r.origin.x, r.origin.y, r.origin.z),
                to(from + btVector3(r.direction.x, r.direction.y, r.direction.z) * 1e4f);
            btCollisionWorld::ClosestRayResultCallback cb(from, to);
            world.rayTest(from, to, cb);
            hits_raw += cb.hasHit();
        }
        raw_rates.push_back(rs.size() / to_seconds(clock.now() - t0));
    }
    const double raw = percentiles(raw_rates).median, ours = percentiles(ours_rates).median;
    std::printf("rays: Bullet %.0f rays/s, PickWorld %.0f rays/s (overhead %.2fx); hits %zu and %zu of %zu\n", raw,
                ours, raw / ours, hits_raw / 5, hits_ours / 5, rs.size());
}

void collision() {
    Scene scene;
    auto box = std::make_shared<const Mesh>(make_box(0.5, 0.5, 0.5));
    std::vector<Transform*> ts;
    interaction::CollisionWorld cw;
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-25, 25);
    std::vector<glm::dvec3> pos;
    for (int i = 0; i < 1000; ++i) {
        pos.push_back({u(rng), u(rng), u(rng)});
        ts.push_back(scene.root().add(std::make_unique<Transform>("t")));
        cw.arm(ts.back()->add(std::make_unique<Shape>("box " + std::to_string(i), box, Material{})),
               interaction::CollisionPrecision::box);
    }
    // Bullet by hand: the same boxes, its own pass.
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btCollisionWorld world(&dispatcher, &broadphase, &config);
    btBoxShape shape(btVector3(0.5f, 0.5f, 0.5f));
    std::vector<std::unique_ptr<btCollisionObject>> objs;
    for (int i = 0; i < 1000; ++i) {
        objs.push_back(std::make_unique<btCollisionObject>());
        objs.back()->setCollisionShape(&shape);
        world.addCollisionObject(objs.back().get());
    }
    SteadyClock clock;
    std::vector<double> raw_ms, ours_ms;
    std::uniform_real_distribution<double> step(-0.3, 0.3);
    for (int s = 0; s < 30; ++s) {
        for (std::size_t i = 0; i < pos.size(); ++i) {
            pos[i] += glm::dvec3(step(rng), step(rng), step(rng));
            ts[i]->set_matrix(glm::translate(glm::dmat4(1.0), pos[i]));
            btTransform t;
            t.setIdentity();
            t.setOrigin(btVector3(pos[i].x, pos[i].y, pos[i].z));
            objs[i]->setWorldTransform(t);
        }
        Time t0 = clock.now();
        world.performDiscreteCollisionDetection();
        raw_ms.push_back(ms(clock.now() - t0));
        t0 = clock.now();
        (void)cw.step(scene, s);
        ours_ms.push_back(ms(clock.now() - t0));
    }
    const double raw = percentiles(raw_ms).median, ours = percentiles(ours_ms).median;
    std::printf("collision: 1000 moving boxes, Bullet's pass %.3f ms, CollisionWorld::step %.3f ms (ratio %.2f)\n", raw,
                ours, ours / raw);
}

void skinned() {
    auto model = GltfModel::load(test::source_dir() + "/tests/data/gltf/Fox.glb");
    if (!model) return;
    Scene scene;
    GltfSceneOptions o;
    o.clip = 1;
    auto* a = GltfAnimator::add(scene, scene.root(), std::make_shared<const GltfModel>(std::move(*model)), o);
    interaction::PickWorld pw;
    pw.sync(scene);
    SteadyClock clock;
    std::vector<double> t;
    for (int i = 0; i < 100; ++i) {
        a->pose_at(0.01 * i);
        const Time t0 = clock.now();
        pw.sync(scene);
        (void)pw.pick({{0, 40, 200}, {0, 0, -1}});
        t.push_back(ms(clock.now() - t0) * 1000);
    }
    std::printf("skinned: the Fox at a new pose, sync + refit + one pick: median %.0f us\n", percentiles(t).median);
}

}  // namespace

int main(int argc, char** argv) {
    const std::string what = argc > 1 ? argv[1] : "all";
    if (what == "all" || what == "rays") rays();
    if (what == "all" || what == "collision") collision();
    if (what == "all" || what == "skinned") skinned();
    return 0;
}
