// The zero-moment point of a clip and the whole quality check that includes it. See bench/README.md.
#include <benchmark/benchmark.h>

#include "imhap/core/body.h"
#include "imhap/core/quality.h"
#include "imhap/core/zmp.h"
#include "imhap/motion/motion.h"

namespace {

using namespace imhap;

const Clip& Walk() {
  static const Clip clip = *GenerateMotion("walk", *BuildSkeleton(*MakePresetBody("adult-male")),
                                           std::vector<ParamSetting>{{"steps", "8"}}, GenerateOptions{60.0});
  return clip;
}

void BM_ComputeZmp(benchmark::State& state) {
  const Clip& clip = Walk();
  for (auto _ : state) {
    std::vector<Vec3> zmp = ComputeZmp(clip);
    benchmark::DoNotOptimize(zmp.back());
  }
  state.SetItemsProcessed(int64_t(state.iterations() * clip.frames.size()));
  state.counters["frames"] = double(clip.frames.size());
  state.counters["ns_per_frame"] = benchmark::Counter(double(state.iterations() * clip.frames.size()),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ComputeZmp)->Unit(benchmark::kMicrosecond);

void BM_CheckClip(benchmark::State& state) {
  const Clip& clip = Walk();
  for (auto _ : state) {
    QualityReport report = CheckClip(clip);
    benchmark::DoNotOptimize(report.max_zmp_outside_mm);
  }
  state.counters["frames"] = double(clip.frames.size());
}
BENCHMARK(BM_CheckClip)->Unit(benchmark::kMicrosecond);

}  // namespace
