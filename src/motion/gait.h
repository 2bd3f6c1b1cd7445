// Private helpers for the stepping generators (walk, crouch-walk, turn): feet planted on
// footprints, rolling over the heel or the ball, and legs solved to them, in the sagittal plane of
// each leg. Each leg keeps its own plane at its hip's lateral offset, so the feet stay at hip width.
#pragma once

#include <cstdint>

#include "sagittal_rig.h"

namespace imhap::detail {

// The foot in its sagittal plane, (z, y) relative to the ankle joint centre, flat (rest pose).
struct FootGeometry {
  explicit FootGeometry(const Skeleton& skeleton);
  Vec2 heel = Vec2::Zero();  // heel site
  Vec2 ball = Vec2::Zero();  // metatarsophalangeal joint
  double toe = 0.0;          // ball to toe tip
  double ankle_height = 0.0; // rest height of the ankle above the floor
};

// A foot's pose in its leg's plane: the ankle, the foot's world pitch (positive tips the toes
// down: heel raised) and the toes' world pitch (0 = flat on the floor).
struct FootPose {
  Vec2 ankle = Vec2::Zero();
  double pitch = 0.0;
  double toe_pitch = 0.0;
  std::uint32_t contacts = 0;  // 1 heel, 2 toe tip on the floor
};
inline constexpr std::uint32_t kHeelDown = 1, kToeDown = 2;

Vec2 HeelOf(const FootGeometry& foot, const FootPose& pose);
Vec2 BallOf(const FootGeometry& foot, const FootPose& pose);
Vec2 ToeTipOf(const FootGeometry& foot, const FootPose& pose);

// Flat on the floor with the ankle at forward coordinate `ankle_z` (a footprint).
FootPose FootFlat(const FootGeometry& foot, double ankle_z);
// Rolled about the heel print of the footprint at `ankle_z` to `pitch` (<= 0: toes up).
FootPose FootOnHeel(const FootGeometry& foot, double ankle_z, double pitch);
// Rolled about the ball of the footprint at `ankle_z` to `pitch` (>= 0: heel up), toes flat.
FootPose FootOnBall(const FootGeometry& foot, double ankle_z, double pitch);

// A planted stance foot on the footprint at `ankle_z` under the hip joint centre `hip`: flat
// while the ankle's dorsiflexion stays within `max_dorsiflexion` (rad) and the leg reaches it;
// beyond, the heel rises and the foot rolls over its ball, holding the dorsiflexion at the limit
// (the knee bends), or, where the straight leg could not reach even that, just as far as the
// straight leg needs. The heel rocker (hip behind the heel) is not handled here.
// `leg` receives the leg's solution from `hip` to the returned foot's ankle.
FootPose PlantOnPrint(const SagittalRig& rig, const FootGeometry& foot, double ankle_z, const Vec2& hip,
                      double max_dorsiflexion, TwoLinkSolution* leg);

// A foot hanging from its shank with the ankle bent up by exactly `dorsiflexion` (rad), turned
// about a point of the foot (`pivot_offset` from the ankle, in the flat foot: the heel or the
// ball) that stays at `pivot`: solves the foot's pitch so that the knee, bent ahead, lies the
// thigh's length from `hip` (closed form: two circles). Sets pose (ankle, pitch; toe_pitch
// follows the foot) and the leg, or returns false when the hip is out of reach of that shape.
bool HoldAnkle(const SagittalRig& rig, const Vec2& pivot, const Vec2& pivot_offset, const Vec2& hip,
               double dorsiflexion, FootPose* pose, TwoLinkSolution* leg);

// World pitches of one leg from the hip joint centre to the foot, and its joints' local pitches.
struct LegPitches {
  double hip = 0.0, knee = 0.0, ankle = 0.0, toe = 0.0;  // local pitches (hip relative to the pelvis)
  double thigh = 0.0, shank = 0.0;                        // world pitches
  bool reached = true;
};
LegPitches SolveLeg(const SagittalRig& rig, const Vec2& hip, const FootPose& foot, double pelvis_pitch);
// The same from a leg solution already found.
LegPitches LegFrom(const TwoLinkSolution& ik, const FootPose& foot, double pelvis_pitch);

// Anatomical dorsiflexion (rad) of a leg's ankle: shank world pitch minus the foot's.
inline double Dorsiflexion(const LegPitches& leg, const FootPose& foot) { return leg.shank - foot.pitch; }

// Contact bits of one side's heel and toe tip sites for a foot's contacts.
std::uint32_t SiteContacts(int side, const FootPose& foot);

// Circle-circle intersection in the (z, y) plane: the point at `r1` from `c1` and `r2` from `c2`
// on the side of the line c1 -> c2 given by `left` (counter-clockwise); false when they do not
// meet (the point is then on the line, at `r1` from `c1`).
bool IntersectCircles(const Vec2& c1, double r1, const Vec2& c2, double r2, bool left, Vec2* point);

// Angle of a (z, y) vector from +Y toward +Z: RotatePitch(v, p) adds p to it.
inline double PitchAngleOf(const Vec2& v) { return Atan2(v.x(), v.y()); }

// --- periodic gaits ------------------------------------------------------------------------
// A periodic gait's step k + 1 is step k mirrored across the character's sagittal plane (x = 0,
// left and right swapped) and moved one step length forward, exactly, when the body is mirror
// symmetric: the generators compute one step and copy the rest.

// Left and right segments, offsets, masses, CoMs and sites mirror each other exactly.
bool IsMirrorSymmetric(const Skeleton& skeleton);

// `in` mirrored across x = 0 (left and right swapped, contacts too), moved `shift` along +Z, its
// time advanced by `dt`.
void MirrorFrame(const ClipFrame& in, double shift, double dt, ClipFrame* out);

}  // namespace imhap::detail
