// Normative data in the tests: Winter's sample trial (Winter 2009, Appendix A, Table A.1, copied
// with its provenance to tests/data/) analysed as Winter does (6 Hz zero-lag low-pass, events from
// the markers, sagittal angles from marker lines), and the natural walk's steady middle stride
// analysed the same way from its joint and site positions, compared curve for curve.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "fixture.h"
#include "gait_clip.h"
#include "imhap/core/quality.h"
#include "imhap/io/character.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/walk.h"

namespace imhap {
namespace {

using namespace gaitlab;

const std::string kWinter = std::string(IMHAP_SOURCE_DIR) + "/tests/data/WinterTableA1.txt";

struct Norm {
  Curves curves;
  double hs1 = 0.0, hs2 = 0.0, to = 0.0;
};

const Norm& Winter() {
  static const Norm norm = [] {
    Norm n;
    Trial raw;
    std::vector<double> toe;
    EXPECT_TRUE(LoadWinter(kWinter, &raw, &toe)) << kWinter;
    const Trial t = Filtered(raw);
    // the events of BIOMECH.md 3a: heel strikes at frames 27.5 and 96.5, toe off at 69.5 (1-based)
    n.hs1 = 26.5;
    n.hs2 = 95.5;
    n.to = 68.5;
    n.curves = CurvesOf(t, n.hs1, n.hs2, n.to, 0.0);
    return n;
  }();
  return norm;
}

bool Printing() { return std::getenv("IMHAP_GAIT_PRINT") != nullptr; }

void Print(const std::string& label, const StrideAnalysis& a) {
  if (!Printing()) return;
  const Curves& w = Winter().curves;
  std::printf("%s: stride %.3f s %.3f m %.3f m/s stance %.1f ds %.1f ff %.1f ho %.1f\n", label.c_str(), a.stride_time,
              a.stride_length, a.speed, a.stance, a.double_support, a.foot_flat, a.heel_off);
  for (int p = 0; p <= 100; p += 2) {
    std::printf("%3d%%  thigh %6.1f %6.1f  knee %6.1f %6.1f  ankle %6.1f %6.1f  foot %6.1f %6.1f\n", p, a.curves.thigh[p],
                w.thigh[p], a.curves.knee[p], w.knee[p], a.curves.ankle[p], w.ankle[p], a.curves.foot[p], w.foot[p]);
  }
}

TEST(GaitNorms, WinterTrialAsPublished) {
  const Norm& n = Winter();
  // BIOMECH.md 3a: knee 16 deg at 14 %, 61 deg at 70 %; ankle -26..-30 at 63 %; TO at 61 %
  EXPECT_NEAR(n.curves.toe_off, 60.9, 0.5);
  const int lr = ArgMax(n.curves.knee, 5, 30), sw = ArgMax(n.curves.knee, 60, 90), pf = ArgMin(n.curves.ankle, 50, 75);
  EXPECT_NEAR(n.curves.knee[lr], 15.5, 1.5);
  EXPECT_NEAR(lr, 15, 3);
  EXPECT_NEAR(n.curves.knee[sw], 60.0, 2.0);
  EXPECT_NEAR(sw, 71, 3);
  EXPECT_NEAR(n.curves.ankle[pf], -25.0, 3.0);
  EXPECT_NEAR(pf, 64, 3);
  // the heel marker has nearly stopped at the documented heel strikes, the toe marker is moving
  Trial raw;
  std::vector<double> toe;
  ASSERT_TRUE(LoadWinter(kWinter, &raw, &toe));
  const Trial t = Filtered(raw);
  std::vector<double> heel;
  for (const LegMarkers& m : t.frames) heel.push_back(m.heel.x);
  const double stop = VelocityCrossing(heel, 70.0, 10, 40, 0.8, true);
  EXPECT_NEAR(stop, n.hs1, 1.5);
}

struct Case {
  std::string label;
  Skeleton skeleton;
};

std::vector<Case> Bodies() {
  std::vector<Case> out;
  for (const std::string& name : test::PresetNames()) out.push_back({name, test::PresetSkeleton(name)});
  auto cmu = LoadCharacter(std::string(IMHAP_SOURCE_DIR) + "/tests/data/characters/cmu_style.bvh");
  EXPECT_TRUE(cmu.has_value());
  if (cmu) out.push_back({"cmu_style.bvh", cmu->skeleton});
  return out;
}

// the steady middle stride of an 8-step walk at defaults, left foot: its second stride
StrideAnalysis Middle(const Clip& clip) { return AnalyseStride(clip, 0, 1); }

TEST(GaitNorms, DefaultWalkMatchesWinter) {
  for (const Case& body : Bodies()) {
    for (double fps : {60.0, 240.0}) {
      const std::string label = body.label + " @" + std::to_string(int(fps));
      const std::vector<ParamSetting> settings = {{"steps", "8"}, {"style", "natural"}};
      auto clip = GenerateMotion("walk", body.skeleton, settings, GenerateOptions{fps});
      ASSERT_TRUE(clip.has_value()) << label << ": " << clip.error().message;
      const StrideAnalysis a = Middle(*clip);
      ASSERT_TRUE(a.ok) << label << ": " << a.why;
      Print(label, a);
      const Curves& w = Winter().curves;
      EXPECT_LE(Rms(a.curves.knee, w.knee), 6.0) << label;
      EXPECT_LE(Rms(a.curves.ankle, w.ankle), 5.0) << label;
      EXPECT_LE(Rms(a.curves.thigh, w.thigh), 5.0) << label;
      const int lr = ArgMax(a.curves.knee, 10, 18);
      EXPECT_GE(a.curves.knee[lr], 12.0) << label;
      EXPECT_LE(a.curves.knee[lr], 20.0) << label;
      const int pf = ArgMin(a.curves.ankle, 50, 75);
      EXPECT_GE(-a.curves.ankle[pf], 18.0) << label;
      EXPECT_LE(-a.curves.ankle[pf], 30.0) << label;
      EXPECT_GE(pf, 58) << label;
      EXPECT_LE(pf, 66) << label;
      const int sw = ArgMax(a.curves.knee, 55, 95);
      EXPECT_GE(a.curves.knee[sw], 55.0) << label;
      EXPECT_LE(a.curves.knee[sw], 65.0) << label;
      EXPECT_GE(sw, 66) << label;
      EXPECT_LE(sw, 75) << label;
      EXPECT_LE(a.foot_flat, 10.0) << label;
      EXPECT_GE(a.heel_off, 30.0) << label;
      EXPECT_LE(a.heel_off, 45.0) << label;
      EXPECT_GE(a.stance, 58.0) << label;
      EXPECT_LE(a.stance, 63.0) << label;
      EXPECT_GE(a.double_support, 16.0) << label;
      EXPECT_LE(a.double_support, 25.0) << label;
      if (Printing()) {
        std::printf("%s: RMS knee %.2f ankle %.2f thigh %.2f; LR knee %.1f at %d; PF %.1f at %d; swing knee %.1f at %d\n",
                    label.c_str(), Rms(a.curves.knee, w.knee), Rms(a.curves.ankle, w.ankle), Rms(a.curves.thigh, w.thigh),
                    a.curves.knee[lr], lr, -a.curves.ankle[pf], pf, a.curves.knee[sw], sw);
      }
    }
  }
}

}  // namespace
}  // namespace imhap
