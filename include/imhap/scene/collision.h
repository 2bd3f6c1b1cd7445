// Collision checks of a clip against boxes: the body as one capsule per segment and, at every
// frame, the signed distance of each capsule to each box (the planner's clearance check: every
// frame, every body segment keeps the scene's margin from every obstacle).
//
// Frames and units: world frame, Y up, metres. A Box is the scene's oriented box (scene.h):
// `size` full extents along its own axes, turned by `yaw` about +Y (YawRotation).
#pragma once

#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/skeleton.h"
#include "imhap/scene/scene.h"

namespace imhap {

// A capsule: every point within `radius` of the segment from `a` to `b` (m, world).
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::Zero();
  double radius = 0.0;
};

// --- the capsule model of a body ------------------------------------------------------------
// One capsule per body segment that has volume: every segment except `sacrum`, a massless link
// from humanoid_root to vl5 that the pelvis and l5 capsules cover. The axes:
//
// | segment            | axis                                                                 |
// |--------------------|----------------------------------------------------------------------|
// | pelvis             | l_hip -> r_hip                                                       |
// | thigh, calf        | hip -> knee, knee -> ankle (talocrural)                              |
// | hindfoot           | ankle -> ball (metatarsophalangeal), lifted as below                 |
// | middistal          | ball -> toe tip site shortened by the radius, lifted as below        |
// | l5 (trunk)         | vl5 -> skullbase shortened by the radius: its top is the skullbase   |
// | skull              | skullbase -> skull_tip shortened by the radius: its top is the vertex |
// | upperarm, forearm  | shoulder -> elbow, elbow -> wrist (radiocarpal)                      |
// | hand               | wrist -> hand tip site shortened by the radius: its end is the tip   |
//
// "Shortened by the radius" moves the end toward the other one by the radius, so the capsule's
// surface ends exactly at the site (the skull capsule's top is the stature in the rest pose).
// The l5 top ends at the skullbase so that the trunk, whose radius is about the head's, does not
// swallow the head and neck.
//
// Radii: a cylinder of body density kBodyDensity with the segment's mass m and its rest span L
// (the distance between the two points named above before shortening: the segment length, and
// hip to hip for the pelvis): r = sqrt(m / (kBodyDensity * pi * L)), clamped to
// [kMinCapsuleRadius, min(kMaxCapsuleRadius, kMaxRadiusPerLength * L)]. The upper clamp binds
// for the pelvis (its mass over 0.19 m would give 0.13 m, a 0.45 m wide hip) and the skull (head
// and neck mass over the 0.13 m vertex height would give 0.12 m; 0.6 L gives a 0.155 m wide
// head, the adult head breadth). adult-male: pelvis 0.115, l5 0.120, skull 0.078, thigh 0.073,
// calf 0.050, upperarm 0.044, forearm 0.038, hand 0.027 m.
//
// Feet: the mass radius of the foot (0.045 m) is thicker than the forefoot and the ball joint is
// on the floor in the rest pose, so both foot capsules use kFootRadiusPerBreadth * foot_breadth
// (0.024 m for adult-male, clamped like the others), and every foot end closer to the floor than
// the radius in the rest pose is lifted along its segment joint's +Y (up at rest) until the
// capsule touches y = 0 from above. The lift is fixed to the foot, so it follows the pose. The
// hindfoot capsule's rear cap covers the heel to one radius behind the ankle (the heel site is
// 0.044 m behind it for adult-male).

// kg/m^3, the density of the body for the radii
inline constexpr double kBodyDensity = 1050.0;
// m, the bounds of every capsule radius
inline constexpr double kMinCapsuleRadius = 0.01;
inline constexpr double kMaxCapsuleRadius = 0.15;
// a radius is at most this fraction of the segment's rest span
inline constexpr double kMaxRadiusPerLength = 0.6;
// the foot capsules' radius as a fraction of Skeleton::foot_breadth
inline constexpr double kFootRadiusPerBreadth = 0.25;
// the most capsules a model has (one per segment)
inline constexpr int kMaxCapsules = kJointCount;

// Model points that capsule ends follow: a joint (0 .. kJointCount - 1) or a site
// (kJointCount + Index(site)), both as ModelPose positions.
constexpr int ModelPoint(Joint joint) { return Index(joint); }
constexpr int ModelPoint(Site site) { return kJointCount + Index(site); }
inline constexpr int kModelPointCount = kJointCount + kSiteCount;

// How one axis end follows a pose: the model point `point`, moved the fraction `along` of the
// way to the model point `toward`, then by `offset` (m) in the segment joint's frame.
struct CapsuleEnd {
  int point = 0;
  int toward = 0;
  double along = 0.0;
  Vec3 offset = Vec3::Zero();
};

// One capsule of the model.
struct CapsuleSegment {
  std::string_view segment;   // H-Anim segment name (kSegmentNames)
  Joint joint = Joint::kHumanoidRoot;  // the joint that drives the segment; offsets are in its frame
  double radius = 0.0;        // m
  CapsuleEnd a, b;            // the axis ends
};

// The capsules of a body, built once from its skeleton by MakeCapsuleModel.
struct CapsuleModel {
  std::vector<CapsuleSegment> segments;  // (size() <= kMaxCapsules), in joint order

  int size() const { return int(segments.size()); }
};

// Builds the capsule model of `skeleton` as described above (17 capsules for every preset).
CapsuleModel MakeCapsuleModel(const Skeleton& skeleton);

// Places the model's capsules in a pose: out[i] is segment i's capsule (m, world). `out` must hold
// exactly model.size() capsules (asserted). Allocates nothing.
void PoseCapsules(const CapsuleModel& model, const ModelPose& pose, std::span<Capsule> out);

// The largest lateral extent of the capsules from the root in the rest pose (m): |x| of any axis
// end plus its radius, the upper arms' for every preset (0.247 m for adult-male). Half the width
// a path must keep clear.
double BodyHalfWidth(const CapsuleModel& model, const Skeleton& skeleton);

// The highest point of the capsules (m, world y): the largest axis end y plus its radius;
// -infinity for no capsules.
double CapsulesTop(std::span<const Capsule> capsules);

// --- distances ------------------------------------------------------------------------------

// Signed distance (m) from a point to a box: positive outside (the distance to its surface),
// negative inside (minus the depth below the nearest face).
double PointBoxDistance(const Vec3& point, const Box& box);

// Signed distance (m) between a capsule's surface and a box: the least signed distance from any
// point of the capsule's axis to the box, minus the radius. Positive is the gap, negative the
// penetration depth. Exact up to rounding (closed form: the squared distance is a piecewise
// quadratic of the axis parameter outside the box, the signed distance a maximum of six linear
// functions inside it). When `closest_axis_point` is given it receives the axis point (m, world)
// where the least distance is reached.
double CapsuleBoxDistance(const Capsule& capsule, const Box& box, Vec3* closest_axis_point = nullptr);

// --- clip checks ----------------------------------------------------------------------------

// A box to keep clear of.
struct CollisionObject {
  std::string name;
  Box box;
  // inclusive frame ranges (first, last) in which the object is not checked (a chair while the
  // character sits down on it or stands up from it)
  std::vector<std::pair<int, int>> exempt_frames;
};

// The result of CheckClipCollisions.
struct CollisionReport {
  // m, the least signed distance between any capsule and any object over the checked frames
  // (+infinity when nothing was checked), and where it was reached: the first frame, then the
  // first object, then the first segment in joint order among equal minima
  double min_distance = std::numeric_limits<double>::infinity();
  int frame = -1;
  std::string segment;  // H-Anim segment name
  std::string object;   // CollisionObject::name
  // frames in which some capsule is closer than the margin to some object (distance < margin)
  int frames_below_margin = 0;
  int first_frame_below_margin = -1;
};

// Checks every frame of `clip` (its ClipFrame::model) with the capsules of clip.skeleton against
// every object not exempt at that frame. `margin` (m) only decides frames_below_margin; the
// minimum and its place are exact whatever it is. A broad phase (the body's and each capsule's
// bounding box against each object's, per block of frames) skips only pairs that can neither
// beat the minimum found so far nor come within the margin.
CollisionReport CheckClipCollisions(const Clip& clip, std::span<const CollisionObject> objects, double margin);
// The same with a prebuilt capsule model of clip.skeleton, for the frames first_frame to
// last_frame (inclusive; -1: the last). `known_min`, the least distance already found elsewhere
// (other frames), bounds the search: the report then has a place only for a distance below it
// (frame -1 otherwise), which is what MergeCollisionReport needs; frames_below_margin is exact.
CollisionReport CheckClipCollisions(const Clip& clip, const CapsuleModel& model,
                                    std::span<const CollisionObject> objects, double margin, int first_frame = 0,
                                    int last_frame = -1, double known_min = std::numeric_limits<double>::infinity());

// Adds the report of later frames to `report` (as if both had been checked at once: the least
// distance, the earlier place among equal ones, the frames below the margin summed).
void MergeCollisionReport(CollisionReport* report, const CollisionReport& later);

// The objects of a scene for a clip placed in it: every obstacle's box (named as the obstacle),
// and for each chair its seat box (named as the chair) and, when back_height > 0, its backrest
// ("<chair> backrest"). Both boxes of a chair are exempt during each "stand-up" and "sit-down"
// motion of `clip` that uses that chair, and on the way to it and away from it: before such a
// sit-down, the "turn" in front of the seat and the "walk" up to it (the toes come under its front
// edge), after such a stand-up the same in reverse. A motion's chair is the Clip::chairs entry whose
// seat_front is nearest to the sitting bones (the ischial tuberosities' midpoint) in the motion's
// seated frame (stand-up's first, sit-down's last), and it is the scene chair when its seat_front
// is within 5 cm of SceneChair::front_edge() on the ground and within 1 cm of seat_height.
std::vector<CollisionObject> SceneCollisionObjects(const Scene& scene, const Clip& clip);

}  // namespace imhap
