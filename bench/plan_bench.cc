// Planning plus generation through scenes (issue: a 20 m route with 30 obstacles at 60 fps in
// under 5 ms).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "imhap/core/body.h"
#include "imhap/io/scene_json.h"
#include "imhap/plan/planner.h"
#include "imhap/scene/random_scene.h"

namespace {

using namespace imhap;

const Skeleton& DefaultBody() {
  static const Skeleton skeleton = *BuildSkeleton(*MakePresetBody("adult-male"));
  return skeleton;
}

void Run(benchmark::State& state, const Scene& scene) {
  {
    auto plan = PlanScene(scene, DefaultBody());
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
