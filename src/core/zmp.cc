#include "imhap/core/zmp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "imhap/core/body.h"
#include "imhap/core/quality.h"

namespace imhap {
namespace {

using Mat3 = Eigen::Matrix3d;

const Vec3 kG(0.0, -kGravity, 0.0);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// time step between frames f and f + 1: from the frame times, 1/fps if they do not increase
double Step(const Clip& clip, int f) {
  const double h = clip.frames[f + 1].time - clip.frames[f].time;
  if (h > 0.0 && std::isfinite(h)) return h;
  return clip.fps > 0.0 ? 1.0 / clip.fps : 1.0 / 60.0;
}

// the ZMP of a moment about the world origin and a ground force
Vec3 ZmpOf(const Vec3& moment, const Vec3& force, double weight) {
  // below a millionth of the body weight the vertical force cannot place the ZMP
  if (!(force.y() > 1e-6 * weight)) return Vec3(kNaN, 0.0, kNaN);
  return Vec3(moment.z() / force.y(), 0.0, -moment.x() / force.y());
}

// spin angular momentum of a segment with inertia `inertia` (joint frame) turning from world
// rotation q0 to q1 in h seconds, at the half step: ω from the quaternion of R1 R0⁻¹
Vec3 SpinQuat(const Quat& q0, const Quat& q1, double h, const Mat3& inertia) {
  Quat rel = (q1 * q0.conjugate()).normalized();
  if (rel.w() < 0.0) rel.coeffs() = -rel.coeffs();
  const double s = rel.vec().norm();
  const double angle = 2.0 * std::atan2(s, rel.w());
  const Vec3 axis = s > 0.0 ? Vec3(rel.vec() / s) : Vec3::UnitX();
  const Vec3 omega = axis * (angle / h);
  const Mat3 r = (Quat(Eigen::AngleAxisd(0.5 * angle, axis)) * q0).toRotationMatrix();
  return r * inertia * r.transpose() * omega;
}

// the same from rotation matrices (the independent path)
Vec3 SpinMatrix(const Mat3& r0, const Mat3& r1, double h, const Mat3& inertia) {
  const Eigen::AngleAxisd rel(Mat3(r1 * r0.transpose()));
  double angle = rel.angle();
  Vec3 axis = rel.axis();
  if (angle > kPi) {
    angle = 2.0 * kPi - angle;
    axis = -axis;
  }
  const Vec3 omega = axis * (angle / h);
  const Mat3 r = Eigen::AngleAxisd(0.5 * angle, axis).toRotationMatrix() * r0;
  return r * inertia * r.transpose() * omega;
}

struct Segments {
  std::vector<int> joints;  // segments with mass
  std::vector<Mat3> inertia;
  double mass = 0.0;
};

Segments MassiveSegments(const Skeleton& sk) {
  Segments s;
  for (int j = 0; j < kJointCount; ++j) {
    if (!(sk.segment_mass[j] > 0.0)) continue;
    s.joints.push_back(j);
    s.inertia.push_back(SegmentInertia(sk, j));
    s.mass += sk.segment_mass[j];
  }
  return s;
}

bool ValidRange(const Clip& clip, int first, int last) {
  return first >= 0 && last >= first && last < int(clip.frames.size());
}

}  // namespace

std::vector<std::pair<int, int>> ZmpRanges(const Clip& clip) {
  const int n = int(clip.frames.size());
  std::vector<std::pair<int, int>> motions;
  for (const MotionRecord& m : clip.motions) {
    const int a = std::max(0, m.first_frame), b = std::min(n - 1, m.last_frame);
    if (a <= b) motions.emplace_back(a, b);
  }
  std::sort(motions.begin(), motions.end());
  std::vector<bool> covered(n, false);
  for (const auto& [a, b] : motions) std::fill(covered.begin() + a, covered.begin() + b + 1, true);
  std::vector<std::pair<int, int>> ranges = motions;
  for (int f = 0; f < n;) {
    if (covered[f]) {
      ++f;
      continue;
    }
    int g = f;
    while (g + 1 < n && !covered[g + 1]) ++g;
    ranges.emplace_back(f, g);
    f = g + 1;
  }
  std::sort(ranges.begin(), ranges.end());
  return ranges;
}

std::vector<Vec3> ComputeZmpRange(const Clip& clip, int first, int last) {
  if (!ValidRange(clip, first, last)) return {};
  const Skeleton& sk = clip.skeleton;
  const Segments seg = MassiveSegments(sk);
  const int k = last - first + 1, ns = int(seg.joints.size());
  // world CoMs [frame][segment] and spins at the half steps [interval][segment]
  std::vector<Vec3> com(std::size_t(k) * ns);
  for (int f = 0; f < k; ++f) {
    const ModelPose& m = clip.frames[first + f].model;
    for (int s = 0; s < ns; ++s) com[std::size_t(f) * ns + s] = SegmentCom(sk, m, seg.joints[s]);
  }
  std::vector<Vec3> spin(std::size_t(std::max(0, k - 1)) * ns);
  for (int f = 0; f + 1 < k; ++f) {
    const ModelPose& m0 = clip.frames[first + f].model;
    const ModelPose& m1 = clip.frames[first + f + 1].model;
    const double h = Step(clip, first + f);
    for (int s = 0; s < ns; ++s) {
      const int j = seg.joints[s];
      spin[std::size_t(f) * ns + s] = SpinQuat(m0.joint_orientations[j], m1.joint_orientations[j], h, seg.inertia[s]);
    }
  }
  std::vector<Vec3> zmp(k);
  for (int f = 0; f < k; ++f) {
    // the frame whose derivatives this frame uses: its own inside, its neighbour at the ends
    const int d = k < 3 ? -1 : std::clamp(f, 1, k - 2);
    Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
    for (int s = 0; s < ns; ++s) {
      const double m = sk.segment_mass[seg.joints[s]];
      Vec3 acc = Vec3::Zero(), spin_rate = Vec3::Zero();
      if (d >= 0) {
        const double hm = Step(clip, first + d - 1), hp = Step(clip, first + d);
        const Vec3& cm = com[std::size_t(d - 1) * ns + s];
        const Vec3& c0 = com[std::size_t(d) * ns + s];
        const Vec3& cp = com[std::size_t(d + 1) * ns + s];
        acc = 2.0 * ((cp - c0) / hp - (c0 - cm) / hm) / (hp + hm);
        spin_rate = (spin[std::size_t(d) * ns + s] - spin[std::size_t(d - 1) * ns + s]) / (0.5 * (hp + hm));
      }
      const Vec3 f_i = m * (acc - kG);
      force += f_i;
      moment += com[std::size_t(f) * ns + s].cross(f_i) + spin_rate;
    }
    zmp[f] = ZmpOf(moment, force, seg.mass * kGravity);
  }
  return zmp;
}

std::vector<Vec3> ComputeZmpTotalMomentRange(const Clip& clip, int first, int last) {
  if (!ValidRange(clip, first, last)) return {};
  const Skeleton& sk = clip.skeleton;
  const Segments seg = MassiveSegments(sk);
  const int k = last - first + 1, ns = int(seg.joints.size());
  // whole-body CoM per frame and every segment's position relative to it
  std::vector<Vec3> body(k);
  std::vector<Vec3> rel(std::size_t(k) * ns);
  for (int f = 0; f < k; ++f) {
    const ModelPose& m = clip.frames[first + f].model;
    Vec3 moment = Vec3::Zero();
    for (int s = 0; s < ns; ++s) {
      const int j = seg.joints[s];
      rel[std::size_t(f) * ns + s] = m.joint_positions[j] + m.joint_orientations[j].toRotationMatrix() * sk.segment_com[j];
      moment += sk.segment_mass[j] * rel[std::size_t(f) * ns + s];
    }
    body[f] = moment / seg.mass;
    for (int s = 0; s < ns; ++s) rel[std::size_t(f) * ns + s] -= body[f];
  }
  // angular momentum about the CoM at the half steps
  std::vector<Vec3> h_com(std::max(0, k - 1), Vec3::Zero());
  for (int f = 0; f + 1 < k; ++f) {
    const ModelPose& m0 = clip.frames[first + f].model;
    const ModelPose& m1 = clip.frames[first + f + 1].model;
    const double h = Step(clip, first + f);
    for (int s = 0; s < ns; ++s) {
      const int j = seg.joints[s];
      const Vec3& r0 = rel[std::size_t(f) * ns + s];
      const Vec3& r1 = rel[std::size_t(f + 1) * ns + s];
      h_com[f] += sk.segment_mass[j] * r0.cross(r1) / h;
      h_com[f] += SpinMatrix(m0.joint_orientations[j].toRotationMatrix(), m1.joint_orientations[j].toRotationMatrix(), h,
                             seg.inertia[s]);
    }
  }
  std::vector<Vec3> zmp(k);
  for (int f = 0; f < k; ++f) {
    const int d = k < 3 ? -1 : std::clamp(f, 1, k - 2);
    Vec3 acc = Vec3::Zero(), h_rate = Vec3::Zero();
    if (d >= 0) {
      const double hm = Step(clip, first + d - 1), hp = Step(clip, first + d);
      acc = 2.0 * ((body[d + 1] - body[d]) / hp - (body[d] - body[d - 1]) / hm) / (hp + hm);
      h_rate = (h_com[d] - h_com[d - 1]) / (0.5 * (hp + hm));
    }
    // at an end frame the CoM's own position crosses its neighbour's acceleration; the
    // per-segment form does the same segment by segment, and the relative terms cancel
    const Vec3 force = seg.mass * (acc - kG);
    Vec3 moment = body[f].cross(force) + h_rate;
    if (d >= 0 && d != f) {
      // Σ mᵢ rᵢ(f) × aᵢ(d) − Σ mᵢ rᵢ(d) × aᵢ(d): the relative part of the end-frame lever arm
      const double hm = Step(clip, first + d - 1), hp = Step(clip, first + d);
      for (int s = 0; s < ns; ++s) {
        const double m = sk.segment_mass[seg.joints[s]];
        const Vec3& rm = rel[std::size_t(d - 1) * ns + s];
        const Vec3& r0 = rel[std::size_t(d) * ns + s];
        const Vec3& rp = rel[std::size_t(d + 1) * ns + s];
        const Vec3 rel_acc = 2.0 * ((rp - r0) / hp - (r0 - rm) / hm) / (hp + hm);
        moment += m * (rel[std::size_t(f) * ns + s] - r0).cross(rel_acc);
      }
    }
    zmp[f] = ZmpOf(moment, force, seg.mass * kGravity);
  }
  return zmp;
}

std::vector<Vec3> ComputeZmp(const Clip& clip) {
  std::vector<Vec3> zmp(clip.frames.size(), Vec3(kNaN, 0.0, kNaN));
  for (const auto& [a, b] : ZmpRanges(clip)) {
    const std::vector<Vec3> part = ComputeZmpRange(clip, a, b);
    std::copy(part.begin(), part.end(), zmp.begin() + a);
  }
  return zmp;
}

std::vector<double> ZmpSupportDistance(const Clip& clip, const std::vector<Vec3>& zmp, int first) {
  std::vector<double> out(zmp.size(), kNaN);
  for (std::size_t i = 0; i < zmp.size(); ++i) {
    const int f = first + int(i);
    if (f < 0 || f >= int(clip.frames.size())) continue;
    if (!std::isfinite(zmp[i].x()) || !std::isfinite(zmp[i].z())) continue;
    out[i] = SupportDistance(clip.skeleton, clip.frames[f], Vec2(zmp[i].x(), zmp[i].z()));
  }
  return out;
}

}  // namespace imhap
