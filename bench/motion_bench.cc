// Generation time of each motion clip at 60 fps for the default body, per clip and per frame,
// and the cost of the kinematic building blocks. See bench/README.md.
#include <benchmark/benchmark.h>

#include <string>

#include "imhap/core/body.h"
#include "imhap/core/kinematics.h"
#include "imhap/io/bvh.h"
#include "imhap/io/clip_json.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/sequence.h"

namespace {

using namespace imhap;

const Skeleton& DefaultBody() {
  static const Skeleton skeleton = *BuildSkeleton(*MakePresetBody("adult-male"));
  return skeleton;
}

// generates `motion` once per iteration and reports its frames
void Measure(benchmark::State& state, const Skeleton& skeleton, const char* motion, const std::vector<ParamSetting>& settings) {
  std::size_t frames = 0;
  for (auto _ : state) {
    auto clip = GenerateMotion(motion, skeleton, settings, GenerateOptions{60.0});
    if (!clip) state.SkipWithError(clip.error().message.c_str());
    frames = clip->frames.size();
    benchmark::DoNotOptimize(clip->frames.back().com);
  }
  state.SetItemsProcessed(int64_t(state.iterations() * frames));
  state.counters["frames"] = double(frames);
  state.counters["ns_per_frame"] = benchmark::Counter(double(state.iterations() * frames),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Generate(benchmark::State& state, const char* motion, const char* duration = nullptr) {
  std::vector<ParamSetting> settings;
  if (duration != nullptr) settings.push_back({"duration", duration});
  Measure(state, DefaultBody(), motion, settings);
}
BENCHMARK_CAPTURE(BM_Generate, stand_up, "stand-up")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Generate, sit_down, "sit-down")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Generate, squat, "squat")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Generate, rise, "rise")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Generate, turn, "turn")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Generate, crouch_turn, "crouch-turn")->Unit(benchmark::kMicrosecond);
// ten times longer clips: the difference to the default ones is the cost of the extra frames
// alone, without the keyframe solves
BENCHMARK_CAPTURE(BM_Generate, stand_up_20s, "stand-up", "20")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Generate, squat_15s, "squat", "15")->Unit(benchmark::kMicrosecond);

// stepping motions by number of steps: the difference between 40 and 4 steps over 36 is the
// cost of one step alone, without the start and closing steps and the checks of the first ones
void BM_Steps(benchmark::State& state, const char* motion) {
  Measure(state, DefaultBody(), motion, {{"steps", std::to_string(state.range(0))}});
}
BENCHMARK_CAPTURE(BM_Steps, walk, "walk")->Arg(1)->Arg(4)->Arg(40)->Unit(benchmark::kMicrosecond);

// the same with every step computed: a body whose left hand is 1 g heavier than the right is not
// mirror symmetric, so the generators cannot copy step 2 mirrored into the later steps
const Skeleton& LopsidedBody() {
  static const Skeleton skeleton = [] {
    BodyDescription body = *MakePresetBody("adult-male");
    const double hand = body.segments[Index(Joint::kLRadiocarpal)].mass;
    (void)SetBodyValue(&body, "l_hand.mass", hand + 0.001);
    return *BuildSkeleton(body);
  }();
  return skeleton;
}
void BM_StepsComputed(benchmark::State& state, const char* motion) {
  Measure(state, LopsidedBody(), motion, {{"steps", std::to_string(state.range(0))}});
}
BENCHMARK_CAPTURE(BM_StepsComputed, walk, "walk")->Arg(4)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StepsComputed, crouch_walk, "crouch-walk")->Arg(4)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Steps, crouch_walk, "crouch-walk")->Arg(1)->Arg(4)->Arg(40)->Unit(benchmark::kMicrosecond);

// generates a sequence once per iteration
void MeasureSequence(benchmark::State& state, const std::vector<SequenceStep>& steps) {
  std::size_t frames = 0;
  for (auto _ : state) {
    auto clip = GenerateSequence(DefaultBody(), steps, GenerateOptions{60.0});
    if (!clip) state.SkipWithError(clip.error().message.c_str());
    frames = clip->frames.size();
    benchmark::DoNotOptimize(clip->frames.back().com);
  }
  state.SetItemsProcessed(int64_t(state.iterations() * frames));
  state.counters["frames"] = double(frames);
}

// stand-up, squat, rise, sit-down as one sequence (four solves, 421 frames, joins)
// the cost of one walking step (issue 14: a natural step under 20 us): a walk of `steps` steps at
// 60 fps, the time divided by its steps, both styles in the same run
void BM_WalkStep(benchmark::State& state, const char* style) {
  const std::string steps = std::to_string(state.range(0));
  const std::vector<ParamSetting> settings = {{"style", style}, {"steps", steps}};
  std::size_t frames = 0;
  for (auto _ : state) {
    auto clip = GenerateMotion("walk", DefaultBody(), settings, GenerateOptions{60.0});
    if (!clip) state.SkipWithError(clip.error().message.c_str());
    frames = clip->frames.size();
    benchmark::DoNotOptimize(clip->frames.back().com);
  }
  state.counters["frames"] = double(frames);
  state.counters["us_per_step"] = benchmark::Counter(double(state.iterations() * state.range(0)) * 1e-6,
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_NaturalWalkStep(benchmark::State& state) { BM_WalkStep(state, "natural"); }
void BM_PaperWalkStep(benchmark::State& state) { BM_WalkStep(state, "paper"); }
BENCHMARK(BM_NaturalWalkStep)->Arg(8)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperWalkStep)->Arg(8)->Arg(40)->Unit(benchmark::kMicrosecond);

void BM_Sequence(benchmark::State& state) {
  std::vector<SequenceStep> steps;
  for (const char* m : {"stand-up", "squat", "rise", "sit-down"}) steps.push_back({m, {}, "bench"});
  MeasureSequence(state, steps);
}
BENCHMARK(BM_Sequence)->Unit(benchmark::kMicrosecond);

// the README's main job: the paper's Fig. 15 (stand-up, walk 4 steps, squat, crouch-walk 4 steps,
// rise), as `imhap demo` generates it
void BM_Demo(benchmark::State& state) {
  MeasureSequence(state, {{"stand-up", {{"chair_height", "0.45"}}, "bench"},
                          {"walk", {{"steps", "4"}, {"step_length", "0.65"}}, "bench"},
                          {"squat", {{"hip_height", "0.45"}}, "bench"},
                          {"crouch-walk", {{"steps", "4"}, {"step_length", "0.40"}}, "bench"},
                          {"rise", {}, "bench"}});
}
BENCHMARK(BM_Demo)->Unit(benchmark::kMicrosecond);

void BM_ForwardKinematics(benchmark::State& state) {
  const Skeleton& skeleton = DefaultBody();
  Pose pose = Pose::Rest(skeleton);
  for (int j = 0; j < kJointCount; ++j) pose.rotations[j] = PitchRotation(0.01 * j);
  ModelPose model;
  for (auto _ : state) {
    ForwardKinematics(skeleton, pose, &model);
    benchmark::DoNotOptimize(model.site_positions[0]);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ForwardKinematics);

void BM_CenterOfMass(benchmark::State& state) {
  const Skeleton& skeleton = DefaultBody();
  ModelPose model;
  ForwardKinematics(skeleton, Pose::Rest(skeleton), &model);
  for (auto _ : state) benchmark::DoNotOptimize(CenterOfMass(skeleton, model));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CenterOfMass);

void BM_WriteJson(benchmark::State& state) {
  const Clip clip = *GenerateMotion("stand-up", DefaultBody(), {}, GenerateOptions{60.0});
  for (auto _ : state) benchmark::DoNotOptimize(ClipToJson(clip).size());
  state.SetItemsProcessed(int64_t(state.iterations() * clip.frames.size()));
}
BENCHMARK(BM_WriteJson)->Unit(benchmark::kMicrosecond);

void BM_WriteBvh(benchmark::State& state) {
  const Clip clip = *GenerateMotion("stand-up", DefaultBody(), {}, GenerateOptions{60.0});
  for (auto _ : state) benchmark::DoNotOptimize(ClipToBvh(clip).size());
  state.SetItemsProcessed(int64_t(state.iterations() * clip.frames.size()));
}
BENCHMARK(BM_WriteBvh)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
