// The H-Anim LOA 1 skeleton: 18 joints, 18 segments (one driven by each joint) and named sites.
//
// Joints are stored in topological order (parent index < child index), so forward kinematics is
// one forward loop and subtree sums one reversed loop. Every joint's rest frame is parallel to the
// world frame: the rest pose is the skeleton with all local rotations at identity, standing
// upright with straight legs and hanging arms, facing +Z, the feet flat on the floor (y = 0).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "imhap/core/types.h"

namespace imhap {

inline constexpr int kJointCount = 18;

// LOA 1 joints in topological order (H-Anim 2.0 names in kJointNames).
enum class Joint : std::uint8_t {
  kHumanoidRoot,
  kSacroiliac,
  kLHip,
  kLKnee,
  kLTalocrural,
  kLMetatarsophalangeal,
  kRHip,
  kRKnee,
  kRTalocrural,
  kRMetatarsophalangeal,
  kVl5,
  kSkullbase,
  kLShoulder,
  kLElbow,
  kLRadiocarpal,
  kRShoulder,
  kRElbow,
  kRRadiocarpal,
};

constexpr int Index(Joint joint) { return static_cast<int>(joint); }

// H-Anim 2.0 joint names, indexed by Joint.
inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "humanoid_root", "sacroiliac", "l_hip",     "l_knee",     "l_talocrural", "l_metatarsophalangeal",
    "r_hip",         "r_knee",     "r_talocrural", "r_metatarsophalangeal", "vl5", "skullbase",
    "l_shoulder",    "l_elbow",    "l_radiocarpal", "r_shoulder", "r_elbow",    "r_radiocarpal"};

// H-Anim 1.1 joint names (accepted as aliases), indexed by Joint.
inline constexpr std::array<std::string_view, kJointCount> kJointNames11 = {
    "HumanoidRoot", "sacroiliac", "l_hip",   "l_knee",   "l_ankle", "l_midtarsal",
    "r_hip",        "r_knee",     "r_ankle", "r_midtarsal", "vl5",  "skullbase",
    "l_shoulder",   "l_elbow",    "l_wrist", "r_shoulder", "r_elbow", "r_wrist"};

// Segment driven by each joint (H-Anim 2.0 LOA 1 names), indexed by Joint.
inline constexpr std::array<std::string_view, kJointCount> kSegmentNames = {
    "sacrum", "pelvis", "l_thigh", "l_calf", "l_hindfoot", "l_middistal",
    "r_thigh", "r_calf", "r_hindfoot", "r_middistal", "l5", "skull",
    "l_upperarm", "l_forearm", "l_hand", "r_upperarm", "r_forearm", "r_hand"};

// Parent of each joint (-1 for the root), indexed by Joint.
inline constexpr std::array<int, kJointCount> kJointParents = {-1, 0, 1, 2, 3, 4, 1, 6, 7, 8,
                                                               0, 10, 10, 12, 13, 10, 15, 16};

// Named points fixed to a segment. Names say what they are.
enum class Site : std::uint8_t {
  kLHeel,                 // back of the left heel, on the floor in the rest pose
  kLToeTip,               // tip of the left foot, on the floor in the rest pose
  kRHeel,
  kRToeTip,
  kLHandTip,              // tip of the left middle finger
  kRHandTip,
  kSkullTip,              // top of the head (vertex); its rest height is the stature
  kLIschialTuberosity,    // left sitting bone: the pelvis' contact with a seat
  kRIschialTuberosity,
};
inline constexpr int kSiteCount = 9;
constexpr int Index(Site site) { return static_cast<int>(site); }

inline constexpr std::array<std::string_view, kSiteCount> kSiteNames = {
    "l_heel", "l_toe_tip", "r_heel", "r_toe_tip", "l_hand_tip", "r_hand_tip", "skull_tip",
    "l_ischial_tuberosity", "r_ischial_tuberosity"};

// Joint each site is fixed to, indexed by Site.
inline constexpr std::array<Joint, kSiteCount> kSiteJoints = {
    Joint::kLTalocrural, Joint::kLMetatarsophalangeal, Joint::kRTalocrural,
    Joint::kRMetatarsophalangeal, Joint::kLRadiocarpal, Joint::kRRadiocarpal,
    Joint::kSkullbase, Joint::kSacroiliac, Joint::kSacroiliac};

// Looks a joint up by its H-Anim 2.0 or 1.1 name; nullopt when unknown.
std::optional<Joint> FindJoint(std::string_view name);
// Looks a segment up by its H-Anim 2.0 name; nullopt when unknown.
std::optional<Joint> FindSegment(std::string_view name);
// Looks a site up by name; nullopt when unknown.
std::optional<Site> FindSite(std::string_view name);

// The immutable runtime skeleton. Built by BuildSkeleton (body.h) from a BodyDescription;
// every member is in SI units and in the joint's rest frame (parallel to the world).
struct Skeleton {
  Skeleton() {
    offsets.fill(Vec3::Zero());
    segment_com.fill(Vec3::Zero());
    site_offsets.fill(Vec3::Zero());
  }
  std::string name;                                 // preset or file name
  std::string description;                          // free text of a body file
  double stature = 0.0;                             // m, rest height of skull_tip
  double total_mass = 0.0;                          // kg, sum of segment masses
  Vec3 root_rest_position = Vec3::Zero();           // m, world position of humanoid_root at rest
  std::array<Vec3, kJointCount> offsets{};          // m, joint origin in the parent's frame (root: 0)
  std::array<double, kJointCount> segment_mass{};   // kg
  std::array<Vec3, kJointCount> segment_com{};      // m, segment CoM in its joint's frame
  std::array<double, kJointCount> segment_length{}; // m, see docs/body.md for each definition
  std::array<Vec3, kSiteCount> site_offsets{};      // m, site in its joint's frame
  double foot_breadth = 0.0;                        // m, width of the foot's support
};

}  // namespace imhap
