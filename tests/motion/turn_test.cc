#include "imhap/motion/turn.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fixture.h"
#include "imhap/core/rom.h"
#include "imhap/motion/sequence.h"
#include "motion_checks.h"

namespace imhap {
namespace {

using test::PresetSkeleton;
using test::Uniform;

const GenerateOptions kOptions{60.0};

TEST(Turn, EndsStandingOnTheSpotTurnedByTheAngle) {
  auto rng = test::Rng(501);
  for (const std::string& name : test::PresetNames()) {
    const Skeleton sk = PresetSkeleton(name);
    ModelPose rest;
    ForwardKinematics(sk, Pose::Rest(sk), &rest);
    for (int trial = 0; trial < 8; ++trial) {
      TurnParams p;
      p.angle = Uniform(rng, -180, 180);
      p.max_step_angle = Uniform(rng, 25, 50);
      p.step_height = Uniform(rng, 0.01, 0.03);
      p.step_duration = Uniform(rng, 0.3, 0.8);
      p.lead = int(Uniform(rng, 0, 2.99));
      const std::string label = name + " angle " + std::to_string(p.angle);
      auto clip = GenerateTurn(sk, p, kOptions);
      ASSERT_TRUE(clip.has_value()) << label << ": " << clip.error().message;
      test::ExpectValidClip(*clip, label);
      // the end pose is the rest pose turned about the vertical through the point between the feet
      // (to 0.1 um: a straight leg solved by IK bends by ~1e-8 rad, see leg_ik.h)
      const Quat turn = YawRotation(DegreesToRadians(p.angle));
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_NEAR((clip->frames.front().model.joint_positions[j] - rest.joint_positions[j]).norm(), 0.0, 1e-7) << label;
        EXPECT_NEAR((clip->frames.back().model.joint_positions[j] - turn * rest.joint_positions[j]).norm(), 0.0, 1e-7)
            << label << " " << kJointNames[j];
      }
      EXPECT_NEAR(clip->motions[0].end_heading, DegreesToRadians(p.angle), 1e-12);
      EXPECT_EQ(clip->motions[0].end_position, Vec3::Zero());
      // feet take turns: at every frame at least one foot is flat on the floor; each steps
      // ceil(|angle| / max_step_angle) times
      const int parts = int(std::ceil(std::abs(p.angle) / p.max_step_angle - 1e-9));
      int downs[2] = {0, 0};
      for (const Keyframe& k : clip->keyframes) {
        if (k.name == "left down") ++downs[0];
        if (k.name == "right down") ++downs[1];
      }
      EXPECT_EQ(downs[0], parts) << label;
      EXPECT_EQ(downs[1], parts) << label;
      const std::uint32_t left = ContactBit(Site::kLHeel) | ContactBit(Site::kLToeTip);
      const std::uint32_t right = ContactBit(Site::kRHeel) | ContactBit(Site::kRToeTip);
      for (const ClipFrame& f : clip->frames) {
        EXPECT_TRUE((f.contacts & left) == left || (f.contacts & right) == right) << label << " t " << f.time;
      }
      // the first foot to lift is the lead: auto = the side of the turn
      const int lead = p.lead == 0 ? (p.angle >= 0 ? 0 : 1) : p.lead - 1;
      for (const ClipFrame& f : clip->frames) {
        if (f.contacts == (left | right)) continue;
        EXPECT_EQ(f.contacts, lead == 0 ? right : left) << label;
        break;
      }
    }
  }
}

TEST(Turn, APlantedFootDoesNotTurnWhileThePelvisDoes) {
  const Skeleton sk = PresetSkeleton("adult-male");
  TurnParams p;
  p.angle = 60;
  p.max_step_angle = 60;
  auto clip = GenerateTurn(sk, p, kOptions);
  ASSERT_TRUE(clip.has_value()) << clip.error().message;
  // while the left foot steps, the right stays where it was and the pelvis turns half as far
  for (const ClipFrame& f : clip->frames) {
    if (f.phase != 1) continue;
    const Quat right_foot = f.model.joint_orientations[Index(Joint::kRTalocrural)];
    EXPECT_NEAR(right_foot.angularDistance(Quat::Identity()), 0.0, 1e-9);
    const Quat left_foot = f.model.joint_orientations[Index(Joint::kLTalocrural)];
    const Quat pelvis = f.pose.rotations[Index(Joint::kHumanoidRoot)];
    // the pelvis faces the mean heading of the feet (the lifted foot may tip, about its own axis)
    const Vec3 forward = left_foot * Vec3::UnitZ();
    const double left_heading = std::atan2(forward.x(), forward.z());
    const Vec3 pf = pelvis * Vec3::UnitZ();
    EXPECT_NEAR(std::atan2(pf.x(), pf.z()), 0.5 * left_heading, 1e-9);
  }
}

TEST(Turn, RejectsWhatCannotBeDone) {
  const Skeleton sk = PresetSkeleton("adult-male");
  TurnParams p;
  p.angle = 200;
  auto wide = GenerateTurn(sk, p, kOptions);
  ASSERT_FALSE(wide);
  EXPECT_EQ(wide.error().message, "turn: angle = 200 deg is outside [-180, 180] deg");
  p = TurnParams{};
  p.max_step_angle = 60;
  p.dip = 0.0;  // straight legs cannot reach feet turned 30 deg against the pelvis
  auto stiff = GenerateTurn(sk, p, kOptions);
  ASSERT_FALSE(stiff);
  EXPECT_NE(stiff.error().message.find("raise dip"), std::string::npos) << stiff.error().message;
}


// ---- crouch-turn ----

// the squat's last frame for a depth (what the crouch turn must start from)
ClipFrame SquatBottomFrame(const Skeleton& sk, const std::string& hip_height) {
  auto squat = GenerateMotion("squat", sk, std::vector<ParamSetting>{{"hip_height", hip_height}}, kOptions);
  EXPECT_TRUE(squat.has_value()) << squat.error().message;
  return squat->frames.back();
}

struct CrouchCase {
  std::string body, hip_height, angle;
};

TEST(CrouchTurn, StartsInTheSquatBottomAndEndsInItTurnedByTheAngle) {
  // the default depth (0.55 m) and others, on an adult and a child
  const std::vector<CrouchCase> cases = {
      {"adult-male", "0.55", "90"},  {"adult-male", "0.45", "-45"}, {"adult-male", "0.7", "180"},
      {"adult-male", "0.85", "90"},  {"child", "0.55", "90"},       {"child", "0.45", "180"},
      {"child", "0.35", "-45"},      {"child", "0.4", "90"},
  };
  const std::uint32_t heels[2] = {ContactBit(Site::kLHeel), ContactBit(Site::kRHeel)};
  const std::uint32_t toes[2] = {ContactBit(Site::kLToeTip), ContactBit(Site::kRToeTip)};
  for (const CrouchCase& c : cases) {
    const std::string label = c.body + " hip_height " + c.hip_height + " angle " + c.angle;
    const Skeleton sk = PresetSkeleton(c.body);
    const ClipFrame bottom = SquatBottomFrame(sk, c.hip_height);
    const std::vector<ParamSetting> settings = {{"hip_height", c.hip_height}, {"angle", c.angle}};
    auto clip = GenerateMotion("crouch-turn", sk, settings, kOptions);
    ASSERT_TRUE(clip.has_value()) << label << ": " << clip.error().message;
    test::ExpectValidClip(*clip, label);
    const double angle = std::stod(c.angle);
    const Quat turn = YawRotation(DegreesToRadians(angle));
    // first frame: the squat's last; last frame: that turned about +Y through the ground origin
    for (int j = 0; j < kJointCount; ++j) {
      EXPECT_LT((clip->frames.front().model.joint_positions[j] - bottom.model.joint_positions[j]).norm(), 1e-9)
          << label << " " << kJointNames[j];
      EXPECT_LT((clip->frames.back().model.joint_positions[j] - turn * bottom.model.joint_positions[j]).norm(), 1e-6)
          << label << " " << kJointNames[j];
    }
    EXPECT_EQ(clip->frames.front().contacts, bottom.contacts) << label;
    EXPECT_EQ(clip->frames.back().contacts, bottom.contacts) << label;
    const MotionRecord& record = clip->motions.at(0);
    EXPECT_EQ(record.motion, "crouch-turn");
    EXPECT_NEAR(record.end_heading, DegreesToRadians(angle), 1e-12) << label;
    EXPECT_EQ(record.end_position, Vec3::Zero()) << label;
    EXPECT_FALSE(record.quasi_static);
    EXPECT_EQ(record.next_lead, angle >= 0 ? "left" : "right") << label;
    ASSERT_GE(clip->keyframes.size(), 2u);
    EXPECT_EQ(clip->keyframes.front().name, "squat");
    EXPECT_EQ(clip->keyframes.back().name, "squat");
    // ceil(|angle| / 30) pairs of steps of 0.6 s each foot
    const int parts = int(std::ceil(std::abs(angle) / 30.0 - 1e-9));
    EXPECT_EQ(clip->frames.size(), std::size_t(2 * parts * 36 + 1)) << label;
    int downs[2] = {0, 0};
    for (const Keyframe& k : clip->keyframes) {
      downs[0] += k.name == "left down";
      downs[1] += k.name == "right down";
    }
    EXPECT_EQ(downs[0], parts) << label;
    EXPECT_EQ(downs[1], parts) << label;

    const double hip_height = std::stod(c.hip_height);
    double heel_rise = 0.0;
    for (std::size_t f = 0; f < clip->frames.size(); ++f) {
      const ClipFrame& frame = clip->frames[f];
      // no dip: the hips stay at the squat's depth
      EXPECT_NEAR(frame.model.joint_positions[Index(Joint::kLHip)].y(), hip_height, 1e-9) << label << " frame " << f;
      EXPECT_NEAR(frame.model.joint_positions[Index(Joint::kRHip)].y(), hip_height, 1e-9) << label << " frame " << f;
      // the hips circle the ground origin at the squat's distance from it
      const Vec3 hips = 0.5 * (frame.model.joint_positions[Index(Joint::kLHip)] + frame.model.joint_positions[Index(Joint::kRHip)]);
      const Vec3 bottom_hips =
          0.5 * (bottom.model.joint_positions[Index(Joint::kLHip)] + bottom.model.joint_positions[Index(Joint::kRHip)]);
      EXPECT_NEAR(Vec2(hips.x(), hips.z()).norm(), Vec2(bottom_hips.x(), bottom_hips.z()).norm(), 1e-9) << label;
      // every frame stands on a foot: its toe tip planted at least
      EXPECT_TRUE((frame.contacts & toes[0]) || (frame.contacts & toes[1])) << label << " frame " << f;
      for (int side = 0; side < 2; ++side) {
        const Site heel = side == 0 ? Site::kLHeel : Site::kRHeel;
        // a heel is only ever off the floor over a planted toe (rolled onto the ball) or in flight
        if ((frame.contacts & heels[side]) != 0) {
          EXPECT_NE(frame.contacts & toes[side], 0u) << label;
        }
        if ((frame.contacts & toes[side]) != 0 && (frame.contacts & heels[side]) == 0) {
          heel_rise = std::max(heel_rise, frame.model.site_positions[Index(heel)].y() - bottom.model.site_positions[Index(heel)].y());
        }
      }
      // planted sites do not slide between frames in which they stay planted
      if (f == 0) continue;
      const ClipFrame& previous = clip->frames[f - 1];
      for (int s = 0; s < 4; ++s) {
        const std::uint32_t bit = ContactBit(Site(s));
        if ((frame.contacts & bit) == 0 || (previous.contacts & bit) == 0) continue;
        EXPECT_LT((frame.model.site_positions[s] - previous.model.site_positions[s]).norm(), 1e-6)
            << label << " " << kSiteNames[s] << " frame " << f;
      }
    }
    // the heels of the planted feet rise a little where the turned legs would bend the ankles
    // beyond the squat's 20 deg
    EXPECT_LT(heel_rise, 0.02) << label;
  }
}

TEST(CrouchTurn, APlantedFootStaysAtTheSquatsAnkleLimitOrFlat) {
  const Skeleton sk = PresetSkeleton("adult-male");
  CrouchTurnParams p;
  p.hip_height = 0.7;
  p.ankle_dorsiflexion = 15;  // a squat with the knees less far forward keeps its own limit
  auto clip = GenerateCrouchTurn(sk, p, kOptions);
  ASSERT_TRUE(clip.has_value()) << clip.error().message;
  int rolled = 0;
  for (const ClipFrame& f : clip->frames) {
    for (int side = 0; side < 2; ++side) {
      const Joint ankle = side == 0 ? Joint::kLTalocrural : Joint::kRTalocrural;
      const std::uint32_t heel = ContactBit(side == 0 ? Site::kLHeel : Site::kRHeel);
      const std::uint32_t toe = ContactBit(side == 0 ? Site::kLToeTip : Site::kRToeTip);
      const double dorsiflexion = AnatomicalAngleDegrees(ankle, f.pose.rotations[Index(ankle)]);
      EXPECT_LE(dorsiflexion, 15.0 + 1e-6) << f.time;
      if ((f.contacts & toe) != 0 && (f.contacts & heel) == 0) {
        EXPECT_NEAR(dorsiflexion, 15.0, 1e-5) << f.time;
        ++rolled;
      }
    }
  }
  // the squat's ankles are at the limit, so the turned legs roll a foot onto its ball in every
  // frame but the ends
  EXPECT_EQ(rolled, int(clip->frames.size()) - 1);
}

TEST(CrouchTurn, ThePelvisFacesTheMeanOfTheFeetsHeadings) {
  const Skeleton sk = PresetSkeleton("child");
  CrouchTurnParams p;
  p.hip_height = 0.45;
  p.angle = -60;
  auto clip = GenerateCrouchTurn(sk, p, kOptions);
  ASSERT_TRUE(clip.has_value()) << clip.error().message;
  const ClipFrame bottom = SquatBottomFrame(sk, "0.45");
  const Quat bottom_root = bottom.pose.rotations[Index(Joint::kHumanoidRoot)];
  auto heading = [](const Quat& q) {
    const Vec3 forward = q * Vec3::UnitZ();
    return std::atan2(forward.x(), forward.z());
  };
  for (const ClipFrame& f : clip->frames) {
    // the feet's headings (a tipped foot's forward axis still points along its heading)
    const double left = heading(f.model.joint_orientations[Index(Joint::kLTalocrural)]);
    const double right = heading(f.model.joint_orientations[Index(Joint::kRTalocrural)]);
    const Quat root = f.pose.rotations[Index(Joint::kHumanoidRoot)];
    const Quat expected = YawRotation(0.5 * (left + right)) * bottom_root;
    EXPECT_LT(root.angularDistance(expected), 1e-9) << f.time;
  }
}

TEST(CrouchTurn, JoinsTheCrouchWalkAtTheSameDepth) {
  // the planner's corner under a low obstacle: squat, crouch-walk, crouch-turn, crouch-walk, rise
  const std::vector<CrouchCase> cases = {{"adult-male", "0.45", "90"}, {"adult-male", "0.6", "-45"},
                                         {"child", "0.45", "180"}};
  for (const CrouchCase& c : cases) {
    const std::string label = c.body + " hip_height " + c.hip_height + " angle " + c.angle;
    const Skeleton sk = PresetSkeleton(c.body);
    const std::vector<SequenceStep> steps = {{"squat", {{"hip_height", c.hip_height}}, "a"},
                                             {"crouch-walk", {{"steps", "2"}, {"step_length", "0.3"}}, "b"},
                                             {"crouch-turn", {{"angle", c.angle}}, "c"},
                                             {"crouch-walk", {{"steps", "3"}, {"step_length", "0.3"}}, "d"},
                                             {"rise", {}, "e"}};
    auto parts = GenerateSequenceParts(sk, steps, kOptions);
    ASSERT_TRUE(parts.has_value()) << label << ": " << parts.error().message;
    ASSERT_EQ(parts->size(), 5u);
    // every motion starts where the one before ended, to 1e-6 m at every joint
    for (std::size_t i = 1; i < parts->size(); ++i) {
      const ModelPose& end = (*parts)[i - 1].frames.back().model;
      const ModelPose& start = (*parts)[i].frames.front().model;
      for (int j = 0; j < kJointCount; ++j) {
        EXPECT_LT((end.joint_positions[j] - start.joint_positions[j]).norm(), 1e-6)
            << label << " part " << i << " " << kJointNames[j];
      }
    }
    // the depth carried over; the crouch turn kept the crouch walk's position and turned it
    const MotionRecord& turned = (*parts)[2].motions.at(0);
    EXPECT_EQ(turned.parameters[4].name, "hip_height");
    EXPECT_EQ(turned.parameters[4].value, std::stod(c.hip_height)) << label;
    EXPECT_LT((turned.end_position - (*parts)[1].motions.at(0).end_position).norm(), 1e-12) << label;
    EXPECT_NEAR(turned.end_heading, DegreesToRadians(std::stod(c.angle)), 1e-12) << label;
    auto clip = GenerateSequence(sk, steps, kOptions);
    ASSERT_TRUE(clip.has_value()) << label << ": " << clip.error().message;
    test::ExpectValidClip(*clip, label);
  }
}

TEST(CrouchTurn, AZeroAngleIsTheSquatBottomAlone) {
  const Skeleton sk = PresetSkeleton("adult-male");
  CrouchTurnParams p;
  p.angle = 0;
  auto clip = GenerateCrouchTurn(sk, p, kOptions);
  ASSERT_TRUE(clip.has_value()) << clip.error().message;
  ASSERT_EQ(clip->frames.size(), 1u);
  const ClipFrame bottom = SquatBottomFrame(sk, "0.55");
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_LT((clip->frames[0].model.joint_positions[j] - bottom.model.joint_positions[j]).norm(), 1e-9);
  }
  EXPECT_TRUE(clip->motions.at(0).notes.empty());
}

TEST(CrouchTurn, TypedDefaultsEqualTheSpecDefaults) {
  std::vector<double> defaults;
  for (const ParamSpec& spec : CrouchTurnParams::Specs()) defaults.push_back(spec.default_value);
  EXPECT_EQ(CrouchTurnParams{}.ToValues(), defaults);
  const MotionInfo* motion = FindMotion("crouch-turn");
  ASSERT_NE(motion, nullptr);
  EXPECT_EQ(motion->start, Posture::kSquatting);
  EXPECT_EQ(motion->end, Posture::kSquatting);
  EXPECT_EQ(std::vector<std::string_view>(motion->carried.begin(), motion->carried.end()),
            (std::vector<std::string_view>{"hip_height", "ankle_dorsiflexion", "arm_flexion"}));
  // the squat's three parameters have crouch-walk's specs
  const MotionInfo* walk = FindMotion("crouch-walk");
  for (std::string_view name : motion->carried) {
    auto find = [&](const MotionInfo* m) {
      return *std::find_if(m->params.begin(), m->params.end(), [&](const ParamSpec& s) { return s.name == name; });
    };
    EXPECT_EQ(find(motion).default_value, find(walk).default_value) << name;
    EXPECT_EQ(find(motion).min_value, find(walk).min_value) << name;
    EXPECT_EQ(find(motion).max_value, find(walk).max_value) << name;
  }
}

TEST(CrouchTurn, RejectsWhatCannotBeDone) {
  const Skeleton sk = PresetSkeleton("adult-male");
  auto message = [&](const std::vector<ParamSetting>& settings, const GenerateOptions& options = kOptions) {
    auto clip = GenerateMotion("crouch-turn", sk, settings, options);
    return clip ? std::string("(generated)") : clip.error().message;
  };
  EXPECT_EQ(message({{"angle", "200"}}), "crouch-turn: angle = 200 deg is outside [-180, 180] deg");
  EXPECT_EQ(message({{"max_step_angle", "5"}}), "crouch-turn: max_step_angle = 5 deg is outside [10, 60] deg");
  EXPECT_EQ(message({{"ankle_dorsiflexion", "25"}}), "crouch-turn: ankle_dorsiflexion = 25 deg is outside [0, 20] deg");
  EXPECT_EQ(message({{"lead", "up"}}), "crouch-turn: lead = 'up' is not one of auto, left, right");
  // a crouch deeper than the squat can go: the squat's message with its working range
  EXPECT_EQ(message({{"hip_height", "0.25"}}),
            "crouch-turn: the crouch is the squat's bottom, and hip_height = 0.25 m needs knee flexion 141.3 deg, beyond "
            "the 140 deg of the range-of-motion table; a deeper squat needs the heels lifted, which is not implemented; "
            "for this body hip_height must be within [0.262, 0.917] m (with the other parameters as given)");
  EXPECT_EQ(message({{"hip_height", "1.2"}}),
            "crouch-turn: the crouch is the squat's bottom, and hip_height = 1.2 m is not below the standing hip height "
            "of 0.927 m; for this body hip_height must be within [0.262, 0.917] m (with the other parameters as given)");
  // a squat the crouch turn cannot turn in: the lifted leg's hip flexes beyond the table
  EXPECT_EQ(message({{"hip_height", "0.4"}}),
            "crouch-turn: frame 3 needs l_hip flexion 125.1 deg (allowed [-30, 125]) at hip_height 0.4 m with "
            "step_height 0.03 m and max_step_angle 30 deg; for this body hip_height works within [0.44, 0.91] m with "
            "the other parameters as given");
  // a caller trying values (the planner) can leave the scans for the working ranges out
  GenerateOptions quiet = kOptions;
  quiet.suggest_ranges = false;
  EXPECT_EQ(message({{"hip_height", "0.4"}}, quiet),
            "crouch-turn: frame 3 needs l_hip flexion 125.1 deg (allowed [-30, 125]) at hip_height 0.4 m with "
            "step_height 0.03 m and max_step_angle 30 deg");
  EXPECT_EQ(message({{"hip_height", "1.2"}}, quiet),
            "crouch-turn: the crouch is the squat's bottom, and hip_height = 1.2 m is not below the standing hip height "
            "of 0.927 m");
  EXPECT_EQ(message({{"step_duration", "0.2"}}, GenerateOptions{5.0}),
            "crouch-turn: step_duration = 0.2 s at 5 fps gives 1 frame interval for a foot's step; it needs at least 2 "
            "(the foot must leave the floor)");
}

}  // namespace
}  // namespace imhap
