#include "imhap/core/leg_ik.h"

#include <algorithm>
#include <cmath>

namespace imhap {
namespace {

// Unit quaternion of the rotation by angle t about +X from cos t and sin t (t in [0, pi], so
// sin t >= 0), through the half-angle formula that keeps full precision at both ends.
Quat PitchFromCosSin(double cosine, double sine) {
  double c, s;
  if (cosine >= 0.0) {
    c = std::sqrt(0.5 * (1.0 + cosine));
    s = sine / (2.0 * c);
  } else {
    s = std::sqrt(0.5 * (1.0 - cosine));
    c = sine / (2.0 * s);
  }
  const double norm = std::sqrt(c * c + s * s);
  return Quat(c / norm, s / norm, 0.0, 0.0);
}

}  // namespace

LegIkResult SolveLegIk(const Skeleton& skeleton, Side side, const Quat& pelvis_world, const Vec3& hip_world,
                       const Vec3& ankle_target, const Quat& foot_world) {
  LegIkResult out;
  const double thigh = skeleton.offsets[Index(KneeJoint(side))].norm();
  const double shank = skeleton.offsets[Index(AnkleJoint(side))].norm();

  // the hip-ankle line: unit direction e from the hip toward the target
  const Vec3 d = ankle_target - hip_world;
  const double distance = d.norm();
  const double reach_max = thigh + shank;
  const double reach_min = std::abs(thigh - shank);
  const Vec3 e = distance > 1e-12 * reach_max ? Vec3(d / distance) : Vec3(pelvis_world * Vec3(0, -1, 0));
  out.reached = distance <= reach_max * (1.0 + 1e-12) && distance >= reach_min;
  const double reach = std::clamp(distance, reach_min, reach_max);

  // the knee in the leg plane: `along` from the hip along e, `ahead` off the line (>= 0). The
  // height of the triangle comes from Heron's product so that it keeps full precision when the
  // leg is nearly straight (the law of cosines loses half the digits there).
  double along, ahead;
  if (reach > 1e-9 * reach_max) {
    along = 0.5 * ((thigh - shank) * (thigh + shank) / reach + reach);
    const double product = (reach_max + reach) * (reach_max - reach) * (reach + shank - thigh) * (reach + thigh - shank);
    ahead = std::sqrt(std::max(product, 0.0)) / (2.0 * reach);
  } else {  // (nearly) equal segments folded onto each other: the same triangle, no underflow
    along = reach > 0.0 ? 0.5 * ((thigh - shank) * (thigh + shank) / reach + reach) : 0.0;
    ahead = std::sqrt(std::max((thigh - along) * (thigh + along), 0.0));
  }

  // the forward direction g in the plane: the foot's forward direction off the line
  const Vec3 forward = foot_world * Vec3::UnitZ();
  Vec3 g = forward - forward.dot(e) * e;
  const double g_norm = g.norm();
  if (g_norm > 1e-9) {
    g /= g_norm;
  } else {  // the foot points along the leg: its up axis, signed to point forward for a pitched foot
    const Vec3 up = foot_world * Vec3::UnitY();
    const Vec3 b = forward.dot(e) >= 0.0 ? up : Vec3(-up);
    g = (b - b.dot(e) * e).normalized();
  }
  const Vec3 normal = g.cross(e);  // the knee axis: leg frame (normal, -e, g) is the rest frame at rest

  // thigh frame: -Y along the thigh (a e + h g) / thigh, +X the plane normal, +Z = X x Y
  const double cos_hip = along / thigh, sin_hip = ahead / thigh;
  Eigen::Matrix3d thigh_frame;
  thigh_frame.col(0) = normal;
  thigh_frame.col(1) = -cos_hip * e - sin_hip * g;
  thigh_frame.col(2) = -sin_hip * e + cos_hip * g;
  const Quat thigh_world = Quat(thigh_frame).normalized();

  // knee flexion t: the shank ((reach - a) e - h g) / shank seen from the thigh frame is
  // (0, -cos t, -sin t)
  const double cos_knee = (along * (reach - along) - ahead * ahead) / (thigh * shank);
  const double sin_knee = ahead * reach / (thigh * shank);
  out.knee = PitchFromCosSin(cos_knee, sin_knee);

  out.hip = (pelvis_world.conjugate() * thigh_world).normalized();
  out.ankle = ((thigh_world * out.knee).conjugate() * foot_world).normalized();
  return out;
}

}  // namespace imhap
