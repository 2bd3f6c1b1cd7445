// The cost of the collision check: one capsule against one box, posing the capsules of a frame,
// and a whole 20 m walk against 30 boxes beside its route. See bench/README.md.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "imhap/core/body.h"
#include "imhap/motion/motion.h"
#include "imhap/scene/collision.h"

namespace {

using namespace imhap;

const Skeleton& DefaultBody() {
  static const Skeleton skeleton = *BuildSkeleton(*MakePresetBody("adult-male"));
  return skeleton;
}

double Uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// 1024 seeded capsule and box pairs of body-segment size, about a third of them touching
struct Pairs {
  std::vector<Capsule> capsules;
  std::vector<Box> boxes;
};
const Pairs& RandomPairs() {
  static const Pairs pairs = [] {
    Pairs p;
    std::mt19937_64 rng(1);
    for (int i = 0; i < 1024; ++i) {
      Box box;
      box.center = Vec3(Uniform(rng, -1, 1), Uniform(rng, 0, 1.5), Uniform(rng, -1, 1));
      box.size = Vec3(Uniform(rng, 0.2, 1.0), Uniform(rng, 0.2, 1.5), Uniform(rng, 0.2, 1.0));
      box.yaw = Uniform(rng, -kPi, kPi);
      const Vec3 a(Uniform(rng, -1.5, 1.5), Uniform(rng, 0, 1.8), Uniform(rng, -1.5, 1.5));
      const Vec3 d(Uniform(rng, -0.3, 0.3), Uniform(rng, -0.3, 0.3), Uniform(rng, -0.3, 0.3));
      p.capsules.push_back(Capsule{a, a + d, Uniform(rng, 0.02, 0.12)});
      p.boxes.push_back(box);
    }
    return p;
  }();
  return pairs;
}

void BM_CapsuleBoxDistance(benchmark::State& state) {
  const Pairs& pairs = RandomPairs();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(CapsuleBoxDistance(pairs.capsules[i], pairs.boxes[i]));
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CapsuleBoxDistance);

void BM_PoseCapsules(benchmark::State& state) {
  const CapsuleModel model = MakeCapsuleModel(DefaultBody());
  const Clip clip = *GenerateMotion("walk", DefaultBody(), {}, GenerateOptions{60.0});
  std::vector<Capsule> capsules(model.size());
  std::size_t f = 0;
  for (auto _ : state) {
    PoseCapsules(model, clip.frames[f].model, capsules);
    benchmark::DoNotOptimize(capsules.back().b);
    f = (f + 1) % clip.frames.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseCapsules);

// a 20 m walk (31 steps of 0.65 m along +Z) and 30 boxes beside its route: 0.4 to 1.5 m from the
// line on either side, 0.2 to 1 m wide and deep, 0.3 to 2 m tall, turned at random
struct Route {
  Clip clip;
  std::vector<CollisionObject> objects;
};
const Route& WalkRoute() {
  static const Route route = [] {
    Route r;
    const std::vector<ParamSetting> settings = {{"steps", "31"}};
    r.clip = *GenerateMotion("walk", DefaultBody(), settings, GenerateOptions{60.0});
    std::mt19937_64 rng(2);
    for (int i = 0; i < 30; ++i) {
      CollisionObject o;
      o.name = "box " + std::to_string(i);
      o.box.size = Vec3(Uniform(rng, 0.2, 1.0), Uniform(rng, 0.3, 2.0), Uniform(rng, 0.2, 1.0));
      const double side = i % 2 == 0 ? 1.0 : -1.0;
      const double reach = 0.5 * std::hypot(o.box.size.x(), o.box.size.z());
      o.box.center = Vec3(side * (Uniform(rng, 0.4, 1.5) + reach), 0.5 * o.box.size.y(), Uniform(rng, 0.0, 20.0));
      o.box.yaw = Uniform(rng, -kPi, kPi);
      r.objects.push_back(o);
    }
    return r;
  }();
  return route;
}

void BM_CheckClipCollisions(benchmark::State& state) {
  const Route& route = WalkRoute();
  const CapsuleModel model = MakeCapsuleModel(DefaultBody());
  CollisionReport report;
  for (auto _ : state) {
    report = CheckClipCollisions(route.clip, model, route.objects, 0.05);
    // not the double itself: GCC's DoNotOptimize on a double lvalue garbles it (google/benchmark#903)
    benchmark::DoNotOptimize(report.frame);
  }
  const auto frames = int64_t(route.clip.frames.size());
  state.SetItemsProcessed(state.iterations() * frames);
  state.counters["frames"] = double(frames);
  state.counters["min_distance_mm"] = 1000.0 * report.min_distance;
  state.counters["ns_per_frame"] = benchmark::Counter(double(state.iterations() * frames),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CheckClipCollisions)->Unit(benchmark::kMicrosecond);

}  // namespace
