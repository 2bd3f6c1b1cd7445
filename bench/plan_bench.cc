// Planning plus generation through scenes (issue: a 20 m route with 30 obstacles at 60 fps in
// under 5 ms).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "imhap/core/body.h"
#include "imhap/io/scene_json.h"
#include "imhap/plan/planner.h"
#include "imhap/scene/random_scene.h"
#include "../tests/plan/crowded_scene.h"

namespace {

using namespace imhap;

const Skeleton& DefaultBody() {
  static const Skeleton skeleton = *BuildSkeleton(*MakePresetBody("adult-male"));
  return skeleton;
}

void Run(benchmark::State& state, const Scene& scene, bool refused = false) {
  {
    auto plan = PlanScene(scene, DefaultBody());
    if (refused) {
      // a scene the planner must refuse: each iteration is the refusal
      if (plan) {
        state.SkipWithError("planned a scene that should be refused");
        return;
      }
      for (auto _ : state) benchmark::DoNotOptimize(PlanScene(scene, DefaultBody()).has_value());
      return;
    }
    if (!plan) {
      state.SkipWithError(plan.error().message.c_str());
      return;
    }
    state.counters["frames"] = double(plan->clip.frames.size());
    state.counters["motions"] = double(plan->motions.size());
    state.counters["path_m"] = plan->path_length;
  }
  for (auto _ : state) {
    auto plan = PlanScene(scene, DefaultBody());
    benchmark::DoNotOptimize(plan->clip.frames.data());
  }
}

// the figure: a 20 m x 6 m room, 2 long walls + 24 blocking boxes + 4 overhead obstacles
// (and the two end walls)
void BM_PlanRoute20m30Obstacles(benchmark::State& state) {
  RandomSceneOptions options;
  options.length = 20.0;
  options.blocking = 24;
  options.overhead = int(state.range(0));
  const Scene scene = MakeRandomScene(options, std::uint64_t(state.range(1)));
  Run(state, scene);
}
BENCHMARK(BM_PlanRoute20m30Obstacles)->Args({4, 1})->Args({4, 2})->Args({4, 3})->Args({0, 1})->Unit(benchmark::kMillisecond);

// issue 12's planner item: many boxes, the goal walled in (refused) or in an open clearing
// (planned); the budget is 2 s each at 10 000 boxes (docs/planner.md has the figures)
void BM_PlanCrowded(benchmark::State& state) {
  test::CrowdedSceneOptions options;
  options.boxes = int(state.range(0));
  options.walled_in = state.range(1) != 0;
  Run(state, test::MakeCrowdedScene(options), options.walled_in);
}
BENCHMARK(BM_PlanCrowded)
    ->ArgNames({"boxes", "walled_in"})
    ->Args({1000, 1})->Args({3000, 1})->Args({10000, 1})
    ->Args({1000, 0})->Args({3000, 0})->Args({10000, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_PlanExample(benchmark::State& state, const char* file) {
  auto scene = LoadSceneFile(std::string(IMHAP_SOURCE_DIR) + "/examples/scenes/" + file);
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  Run(state, *scene);
}
BENCHMARK_CAPTURE(BM_PlanExample, office, "office.json")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanExample, corridor_duct, "corridor_duct.json")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanExample, waypoints, "waypoints.json")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanExample, around_the_table, "around_the_table.json")->Unit(benchmark::kMillisecond);

}  // namespace
