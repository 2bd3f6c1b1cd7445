#include "imhap/core/skeleton.h"

#include <gtest/gtest.h>

namespace imhap {
namespace {

TEST(Skeleton, JointsAreTopologicallyOrdered) {
  EXPECT_EQ(kJointParents[0], -1);
  for (int j = 1; j < kJointCount; ++j) {
    EXPECT_GE(kJointParents[j], 0) << kJointNames[j];
    EXPECT_LT(kJointParents[j], j) << kJointNames[j];
  }
}

TEST(Skeleton, HasTheEighteenLoa1JointsWithHAnim20Names) {
  const char* expected[] = {"humanoid_root", "sacroiliac", "l_hip", "l_knee", "l_talocrural", "l_metatarsophalangeal",
                            "r_hip", "r_knee", "r_talocrural", "r_metatarsophalangeal", "vl5", "skullbase",
                            "l_shoulder", "l_elbow", "l_radiocarpal", "r_shoulder", "r_elbow", "r_radiocarpal"};
  ASSERT_EQ(kJointCount, 18);
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(kJointNames[j], expected[j]);
  // the H-Anim hierarchy: shoulders and skullbase hang from vl5, hips from sacroiliac
  EXPECT_EQ(kJointParents[Index(Joint::kLShoulder)], Index(Joint::kVl5));
  EXPECT_EQ(kJointParents[Index(Joint::kSkullbase)], Index(Joint::kVl5));
  EXPECT_EQ(kJointParents[Index(Joint::kRHip)], Index(Joint::kSacroiliac));
  EXPECT_EQ(kJointParents[Index(Joint::kVl5)], Index(Joint::kHumanoidRoot));
}

TEST(Skeleton, FindsJointsByHAnim20And11Names) {
  EXPECT_EQ(FindJoint("l_talocrural"), Joint::kLTalocrural);
  EXPECT_EQ(FindJoint("l_ankle"), Joint::kLTalocrural);
  EXPECT_EQ(FindJoint("HumanoidRoot"), Joint::kHumanoidRoot);
  EXPECT_EQ(FindJoint("r_wrist"), Joint::kRRadiocarpal);
  EXPECT_EQ(FindJoint("r_midtarsal"), Joint::kRMetatarsophalangeal);
  EXPECT_FALSE(FindJoint("l_toe").has_value());
  EXPECT_EQ(FindSegment("pelvis"), Joint::kSacroiliac);
  EXPECT_EQ(FindSegment("l_calf"), Joint::kLKnee);
  EXPECT_FALSE(FindSegment("thigh").has_value());
  EXPECT_EQ(FindSite("r_heel"), Site::kRHeel);
  EXPECT_FALSE(FindSite("nose").has_value());
}

TEST(Skeleton, FootSitesSayWhatTheyAre) {
  for (int s = 0; s < kSiteCount; ++s) {
    const Joint j = kSiteJoints[s];
    if (j == Joint::kLTalocrural || j == Joint::kRTalocrural) {
      EXPECT_NE(kSiteNames[s].find("heel"), std::string_view::npos);
    }
    if (j == Joint::kLMetatarsophalangeal || j == Joint::kRMetatarsophalangeal) {
      EXPECT_NE(kSiteNames[s].find("toe"), std::string_view::npos);
    }
  }
}

}  // namespace
}  // namespace imhap
