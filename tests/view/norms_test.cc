#include "imhap/view/norms.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fixture.h"
#include "imhap/motion/motion.h"
#include "imhap/view/render.h"

namespace imhap {
namespace {

const std::string kWinter = std::string(IMHAP_SOURCE_DIR) + "/data/norms/winter_walk.json";

Norms Winter() {
  auto norms = LoadNormsFile(kWinter);
  EXPECT_TRUE(norms) << (norms ? "" : norms.error().message);
  return norms ? *norms : Norms{};
}

const std::vector<ParamSetting> kSixSteps = {ParamSetting{"steps", "6"}};

std::size_t ArgMax(const std::vector<double>& v) { return std::size_t(std::max_element(v.begin(), v.end()) - v.begin()); }
std::size_t ArgMin(const std::vector<double>& v) { return std::size_t(std::min_element(v.begin(), v.end()) - v.begin()); }

TEST(Norms, WinterFileHoldsTheTrialsFigures) {
  const Norms n = Winter();
  ASSERT_EQ(n.percent.size(), 101u);
  EXPECT_EQ(n.percent[14], 14.0);
  EXPECT_EQ(n.cycle, NormCycle::kGait);
  EXPECT_NE(n.citation.find("Winter"), std::string::npos);
  EXPECT_NE(n.citation.find("Table A.1"), std::string::npos);
  EXPECT_NE(n.band.find("no SD"), std::string::npos);
  EXPECT_NEAR(n.toe_off_percent, 58.5, 1e-9);
  ASSERT_EQ(n.curves.size(), 3u);
  const NormCurve& knee = n.curves[0];
  const NormCurve& ankle = n.curves[1];
  const NormCurve& thigh = n.curves[2];
  EXPECT_EQ(knee.quantity, GaitQuantity::kKneeFlexion);
  EXPECT_EQ(ankle.quantity, GaitQuantity::kAnkleDorsiflexion);
  EXPECT_EQ(thigh.quantity, GaitQuantity::kThighFlexion);
  for (const NormCurve& c : n.curves) EXPECT_EQ(c.side, 1);
  // BIOMECH.md §3a / issue 14: knee 15-17 deg at 14 %, swing peak about 61 deg at 70-71 %,
  // ankle about 26 deg plantarflexion at 62-63 %
  EXPECT_NEAR(knee.mean[14], 15.95, 1e-9);
  EXPECT_EQ(ArgMax(knee.mean), 71u);
  EXPECT_NEAR(knee.mean[71], 60.19, 1e-9);
  EXPECT_EQ(ArgMin(ankle.mean), 63u);
  EXPECT_NEAR(ankle.mean[63], -26.2, 1e-9);
  EXPECT_NEAR(thigh.mean[51], -16.85, 1e-9);
  // the band: the stated tolerances
  EXPECT_EQ(knee.sd[0], 6.0);
  EXPECT_EQ(ankle.sd[50], 5.0);
  EXPECT_EQ(thigh.sd[100], 5.0);
}

TEST(Norms, ErrorsNameTheFieldAndTheValue) {
  auto error = [](const std::string& text) {
    auto n = NormsFromJson(text, "n.json");
    EXPECT_FALSE(n) << text;
    return n ? std::string() : n.error().message;
  };
  const std::string head = R"({"format": "imhap-norms", "citation": "X 2000", "percent": [0, 50, 100], )";
  EXPECT_EQ(error(R"({"format": "other"})"), "n.json: format: expected \"imhap-norms\" (is this a norms file? docs/render.md)");
  EXPECT_EQ(error(R"({"format": "imhap-norms", "percent": [0, 100], "curves": []})"), "n.json: citation: missing");
  EXPECT_EQ(error(head + R"("curves": [{"quantity": "elbow", "mean": [1, 2, 3], "sd": [1, 1, 1]}]})"),
            "n.json: curves[0].quantity: unknown quantity 'elbow' (known: knee_flexion, ankle_dorsiflexion, "
            "thigh_flexion, hip_flexion, trunk_lean)");
  EXPECT_EQ(error(head + R"("curves": [{"quantity": "knee_flexion", "mean": [1, 2], "sd": [1, 1, 1]}]})"),
            "n.json: curves[0].mean: 2 values for 3 percent points");
  EXPECT_EQ(error(head + R"("curves": [{"quantity": "knee_flexion", "mean": [1, 2, 3], "sd": [1, -1, 1]}]})"),
            "n.json: curves[0].sd[1]: -1 is negative");
  EXPECT_EQ(error(head + R"("curves": [{"quantity": "knee_flexion", "side": "up", "mean": [1, 2, 3], "sd": [1, 1, 1]}]})"),
            "n.json: curves[0].side: \"up\": expected \"left\" or \"right\"");
  EXPECT_EQ(error(R"({"format": "imhap-norms", "citation": "X", "percent": [0, 60, 50], "curves": []})"),
            "n.json: percent[2]: 50: expected increasing values in [0, 100]");
  EXPECT_EQ(error(head + R"("cycle": "stride", "curves": []})"),
            "n.json: cycle: 'stride': expected \"gait\" (heel strike to heel strike) or \"motion\"");
  EXPECT_EQ(error(head + R"("curves": [{"quantity": "knee_flexion", "mean": [1, "a", 3], "sd": [1, 1, 1]}]})"),
            "n.json: curves[0].mean[1]: expected a number, found string");
  EXPECT_EQ(error("{\"format\": \"imhap-norms\",\n \"citation\": }").rfind("n.json: line 2, column 14: parse error", 0), 0u);
  // a good one
  auto ok = NormsFromJson(head + R"("cycle": "motion", "curves": [{"quantity": "trunk_lean", "label": "trunk",
      "side": "left", "mean": [1, 2, 3], "sd": [0, 1, 2]}]})", "n.json");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->cycle, NormCycle::kMotion);
  EXPECT_EQ(ok->curves[0].quantity, GaitQuantity::kTrunkLean);
  EXPECT_EQ(ok->curves[0].side, 0);
  EXPECT_EQ(ok->curves[0].label, "trunk");
  EXPECT_EQ(ok->toe_off_percent, -1.0);
  EXPECT_EQ(LoadNormsFile("/nonexistent/n.json").error().code, ErrorCode::kIo);
}

// a clip of the rest pose with `pose_at(t)` local rotations, contacts from `contacts_at(f)`
template <typename P, typename C>
Clip MakeClip(int frames, P pose_at, C contacts_at) {
  Clip clip;
  clip.skeleton = test::PresetSkeleton("adult-male");
  MotionRecord m;
  m.motion = "test";
  m.last_frame = frames - 1;
  clip.motions.push_back(m);
  for (int i = 0; i < frames; ++i) {
    ClipFrame f;
    f.time = i / 60.0;
    f.pose = pose_at(clip.skeleton, f.time);
    ForwardKinematics(clip.skeleton, f.pose, &f.model);
    f.com = CenterOfMass(clip.skeleton, f.model);
    f.contacts = contacts_at(i);
    clip.frames.push_back(f);
  }
  return clip;
}

TEST(Norms, AnglesFromPositions) {
  // right hip flexed 20 deg, knee 35 deg, ankle 25 deg of dorsiflexion, trunk 15 deg forward,
  // the whole body turned by 1 rad about the vertical: the sagittal angles do not see the turn
  const Clip clip = MakeClip(
      1,
      [](const Skeleton& sk, double) {
        Pose p = Pose::Rest(sk);
        p.rotations[Index(Joint::kHumanoidRoot)] = YawRotation(1.0);
        p.rotations[Index(Joint::kRHip)] = PitchRotation(DegreesToRadians(-20));   // knee forward
        p.rotations[Index(Joint::kRKnee)] = PitchRotation(DegreesToRadians(35));   // shank back
        p.rotations[Index(Joint::kRTalocrural)] = PitchRotation(DegreesToRadians(-25));
        p.rotations[Index(Joint::kVl5)] = PitchRotation(DegreesToRadians(15));
        return p;
      },
      [](int) { return 0u; });
  const ClipFrame& f = clip.frames[0];
  EXPECT_NEAR(GaitAngleDegrees(f, GaitQuantity::kThighFlexion, 1), 20.0, 1e-9);
  EXPECT_NEAR(GaitAngleDegrees(f, GaitQuantity::kKneeFlexion, 1), 35.0, 1e-9);
  // the shank's world pitch is -20 + 35 = 15 deg (ankle behind the knee: -15 deg from down), the
  // foot's is 15 - 25 = -10 deg (toes up 10 deg): dorsiflexion 10 - (-15) = 25 deg
  EXPECT_NEAR(GaitAngleDegrees(f, GaitQuantity::kAnkleDorsiflexion, 1), 25.0, 1e-9);
  EXPECT_NEAR(GaitAngleDegrees(f, GaitQuantity::kTrunkLean, 1), 15.0, 1e-9);
  EXPECT_NEAR(GaitAngleDegrees(f, GaitQuantity::kHipFlexion, 1), 35.0, 1e-9);
  // the left leg is at rest
  for (GaitQuantity q : {GaitQuantity::kThighFlexion, GaitQuantity::kKneeFlexion, GaitQuantity::kAnkleDorsiflexion}) {
    EXPECT_NEAR(GaitAngleDegrees(f, q, 0), 0.0, 1e-9);
  }
}

TEST(Norms, KneeFromPositionsMatchesTheRotationsOfTheSagittalWalk) {
  auto clip = GenerateMotion("walk", test::PresetSkeleton("tall-adult"), {}, GenerateOptions{});
  ASSERT_TRUE(clip);
  for (std::size_t f = 0; f < clip->frames.size(); f += 7) {
    const FlexionAngles a = FlexionAnglesOf(clip->frames[f]);
    for (int side = 0; side < 2; ++side) {
      EXPECT_NEAR(GaitAngleDegrees(clip->frames[f], GaitQuantity::kKneeFlexion, side), a.knee[side], 1e-6) << f;
    }
  }
}

TEST(Norms, GaitCyclesRunFromHeelStrikeToHeelStrike) {
  // right heel planted in frames [5, 20) and [35, 50) and [65, 70]; the toe 10 frames longer
  auto contacts = [](int f) {
    std::uint32_t c = 0;
    for (int start : {5, 35, 65}) {
      if (f >= start && f < start + 15) c |= ContactBit(Site::kRHeel);
      if (f >= start && f < start + 25) c |= ContactBit(Site::kRToeTip);
    }
    return c;
  };
  const Clip clip = MakeClip(71, [](const Skeleton& sk, double) { return Pose::Rest(sk); }, contacts);
  const std::vector<GaitCycle> cycles = GaitCycles(clip, 1);
  ASSERT_EQ(cycles.size(), 2u);
  EXPECT_EQ(cycles[0].first_frame, 5);
  EXPECT_EQ(cycles[0].last_frame, 35);
  EXPECT_EQ(cycles[0].toe_off_frame, 30);
  EXPECT_EQ(cycles[1].first_frame, 35);
  EXPECT_EQ(cycles[1].last_frame, 65);
  EXPECT_TRUE(GaitCycles(clip, 0).empty());
  // without two strikes: the whole clip
  const std::vector<GaitCycle> whole = NormStretches(clip, NormCycle::kGait, 0);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(whole[0].first_frame, 0);
  EXPECT_EQ(whole[0].last_frame, 70);
  const std::vector<GaitCycle> motions = NormStretches(clip, NormCycle::kMotion, 1);
  ASSERT_EQ(motions.size(), 1u);
  EXPECT_EQ(motions[0].last_frame, 70);
  // the paper's walk: every cycle starts at a heel strike of its foot
  auto walk = GenerateMotion("walk", test::PresetSkeleton("adult-male"), kSixSteps, GenerateOptions{});
  ASSERT_TRUE(walk);
  const std::vector<GaitCycle> right = GaitCycles(*walk, 1);
  ASSERT_GE(right.size(), 2u);
  for (const GaitCycle& c : right) {
    EXPECT_TRUE(HasContact(walk->frames[std::size_t(c.first_frame)], Site::kRHeel));
    EXPECT_FALSE(HasContact(walk->frames[std::size_t(c.first_frame - 1)], Site::kRHeel));
    EXPECT_GT(c.toe_off_frame, c.first_frame);
    EXPECT_LT(c.toe_off_frame, c.last_frame);
  }
}

TEST(Norms, CycleCurveResamplesTheCycle) {
  // knee flexion growing by 1 deg per frame from frame 10: at p % of [10, 40] it is 0.3 p deg
  const Clip clip = MakeClip(
      51,
      [](const Skeleton& sk, double t) {
        Pose p = Pose::Rest(sk);
        p.rotations[Index(Joint::kRKnee)] = PitchRotation(DegreesToRadians(std::max(0.0, t * 60.0 - 10.0)));
        return p;
      },
      [](int) { return 0u; });
  const std::vector<double> percent = {0, 10, 25, 50, 99.5, 100};
  const std::vector<double> v = CycleCurve(clip, GaitCycle{10, 40, -1}, GaitQuantity::kKneeFlexion, 1, percent);
  ASSERT_EQ(v.size(), percent.size());
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(v[i], 0.3 * percent[i], 1e-6) << percent[i];
  EXPECT_NEAR(RmsDifference({1, 2, 3}, {1, 2, 5}), std::sqrt(4.0 / 3.0), 1e-12);
}

// --- the picture --------------------------------------------------------------------------
int CountColour(const std::string& png, unsigned rgb) {
  struct State {
    const std::string* bytes;
    std::size_t at;
  } state{&png, 0};
  cairo_surface_t* s = cairo_image_surface_create_from_png_stream(
      [](void* closure, unsigned char* data, unsigned int length) {
        auto* st = static_cast<State*>(closure);
        if (st->at + length > st->bytes->size()) return CAIRO_STATUS_READ_ERROR;
        std::copy_n(st->bytes->data() + st->at, length, reinterpret_cast<char*>(data));
        st->at += length;
        return CAIRO_STATUS_SUCCESS;
      },
      &state);
  int count = 0;
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    cairo_surface_flush(s);
    const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    const int stride = cairo_image_surface_get_stride(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    for (int y = 0; y < h; ++y) {
      const auto* row = reinterpret_cast<const std::uint32_t*>(data + std::size_t(y) * std::size_t(stride));
      for (int x = 0; x < w; ++x) count += (row[x] & 0xffffffu) == rgb ? 1 : 0;
    }
  }
  cairo_surface_destroy(s);
  return count;
}

TEST(Norms, CurvesViewDrawsTheBands) {
  auto walk = GenerateMotion("walk", test::PresetSkeleton("adult-male"), kSixSteps, GenerateOptions{});
  ASSERT_TRUE(walk);
  const Norms norms = Winter();
  RenderOptions o;
  o.view = RenderView::kCurves;
  o.width = 1200;
  o.height = 900;
  const auto plain = RenderClip(*walk, o);
  ASSERT_TRUE(plain) << plain.error().message;
  o.norms = &norms;
  const auto banded = RenderClip(*walk, o);
  ASSERT_TRUE(banded) << banded.error().message;
  // the band's colour fills a good part of three panels; the plain view has none of it
  EXPECT_EQ(CountColour(*plain, 0xd5dbe3), 0);
  EXPECT_GT(CountColour(*banded, 0xd5dbe3), 3 * 20000);
  EXPECT_EQ(*banded, *RenderClip(*walk, o));  // deterministic
  o.format = RenderFormat::kSvg;
  const auto svg = RenderClip(*walk, o);
  ASSERT_TRUE(svg);
  EXPECT_EQ(*svg, *RenderClip(*walk, o));
  EXPECT_NE(svg->find("rgb(83.529412%,85.882353%,89.019608%)"), std::string::npos);  // the band fill
  // norms are for the curves view only
  o.view = RenderView::kSide;
  auto side = RenderClip(*walk, o);
  ASSERT_FALSE(side);
  EXPECT_EQ(side.error().message, "norms: only the curves view draws normative bands (the view is side)");
}

TEST(Norms, ScriptReproducesTheShippedFile) {
  if (std::system("/usr/bin/python3 -c 'import json' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no /usr/bin/python3";
  const std::string command = "cd " + std::string(IMHAP_SOURCE_DIR) + " && /usr/bin/python3 scripts/winter_norms.py --check";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

}  // namespace
}  // namespace imhap
