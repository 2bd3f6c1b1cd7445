#include "imhap/core/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "imhap/core/format.h"
#include "imhap/core/rom.h"
#include "imhap/core/zmp.h"

namespace imhap {
namespace {

double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain; counter-clockwise hull without collinear points
std::vector<Vec2> ConvexHull(std::vector<Vec2> points) {
  std::sort(points.begin(), points.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (points.size() < 3) return points;
  std::vector<Vec2> hull(2 * points.size());
  std::size_t k = 0;
  for (const Vec2& p : points) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

double SegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

Vec2 Ground(const Vec3& p) { return Vec2(p.x(), p.z()); }

}  // namespace

double SupportDistance(const Skeleton& skeleton, const ClipFrame& frame, const Vec2& q) {
  std::vector<Vec2> points;
  const double half_breadth = 0.5 * skeleton.foot_breadth;
  const Site heels[2] = {Site::kLHeel, Site::kRHeel};
  const Site toes[2] = {Site::kLToeTip, Site::kRToeTip};
  for (int side = 0; side < 2; ++side) {
    const Vec2 heel = Ground(frame.model.site_positions[Index(heels[side])]);
    const Vec2 toe = Ground(frame.model.site_positions[Index(toes[side])]);
    Vec2 along = toe - heel;
    along = along.norm() > 1e-9 ? Vec2(along / along.norm()) : Vec2(0, 1);
    const Vec2 lateral(along.y(), -along.x());
    for (Site s : {heels[side], toes[side]}) {
      if (!HasContact(frame, s)) continue;
      const Vec2 p = Ground(frame.model.site_positions[Index(s)]);
      points.push_back(p + half_breadth * lateral);
      points.push_back(p - half_breadth * lateral);
    }
  }
  for (Site s : {Site::kLIschialTuberosity, Site::kRIschialTuberosity}) {
    if (HasContact(frame, s)) points.push_back(Ground(frame.model.site_positions[Index(s)]));
  }
  if (points.empty()) return std::numeric_limits<double>::infinity();
  const std::vector<Vec2> hull = ConvexHull(points);
  if (hull.size() == 1) return (q - hull[0]).norm();
  if (hull.size() == 2) return SegmentDistance(q, hull[0], hull[1]);
  bool inside = true;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % hull.size()];
    if (Cross(a, b, q) < 0) inside = false;
    nearest = std::min(nearest, SegmentDistance(q, a, b));
  }
  return inside ? -nearest : nearest;
}

Status ValidateThresholds(const QualityThresholds& t) {
  const std::pair<const char*, double> values[] = {
      {"skate_mm", t.skate_mm}, {"penetration_mm", t.penetration_mm}, {"bone_drift_m", t.bone_drift_m},
      {"com_outside_mm", t.com_outside_mm}, {"rom_tolerance_deg", t.rom_tolerance_deg},
      {"com_target_mm", t.com_target_mm}, {"consistency_m", t.consistency_m},
      {"zmp_outside_mm", t.zmp_outside_mm}};
  for (const auto& [name, value] : values) {
    if (!std::isfinite(value) || value < 0.0) {
      return MakeError(ErrorCode::kOutOfRange, std::string("threshold ") + name + " = " + FormatNumber(value) +
                                                   " must be a non-negative number");
    }
  }
  return Status::Ok();
}

QualityReport CheckClip(const Clip& clip, const QualityThresholds& thresholds) {
  QualityReport report;
  const Skeleton& sk = clip.skeleton;
  const int n = int(clip.frames.size());
  report.frame_count = n;

  // foot skate: displacement of a planted foot site from where its contact began (seat
  // contacts may slide: stand-up slides the pelvis along the seat)
  for (Site site : {Site::kLHeel, Site::kLToeTip, Site::kRHeel, Site::kRToeTip}) {
    const int s = Index(site);
    Vec3 anchor = Vec3::Zero();
    bool planted = false;
    for (int f = 0; f < n; ++f) {
      const ClipFrame& frame = clip.frames[f];
      if (!HasContact(frame, Site(s))) {
        planted = false;
        continue;
      }
      const Vec3& p = frame.model.site_positions[s];
      if (!planted) {
        anchor = p;
        planted = true;
        continue;
      }
      const double mm = (p - anchor).norm() * 1000.0;
      if (mm > report.max_skate_mm) {
        report.max_skate_mm = mm;
        report.skate_frame = f;
        report.skate_site = std::string(kSiteNames[s]);
      }
    }
  }

  // floor penetration, bone-length drift
  std::array<double, kJointCount> bone{};
  std::array<double, kSiteCount> site_bone{};
  for (int j = 1; j < kJointCount; ++j) bone[j] = sk.offsets[j].norm();
  for (int s = 0; s < kSiteCount; ++s) site_bone[s] = sk.site_offsets[s].norm();
  for (int f = 0; f < n; ++f) {
    const ModelPose& m = clip.frames[f].model;
    for (int j = 0; j < kJointCount; ++j) {
      const double depth = -m.joint_positions[j].y() * 1000.0;
      if (depth > report.max_penetration_mm) {
        report.max_penetration_mm = depth;
        report.penetration_frame = f;
        report.penetration_point = std::string(kJointNames[j]);
      }
      if (j > 0) {
        const double drift =
            std::abs((m.joint_positions[j] - m.joint_positions[kJointParents[j]]).norm() - bone[j]);
        if (drift > report.max_bone_drift_m) {
          report.max_bone_drift_m = drift;
          report.bone_drift_joint = std::string(kJointNames[j]);
        }
      }
    }
    for (int s = 0; s < kSiteCount; ++s) {
      const double depth = -m.site_positions[s].y() * 1000.0;
      if (depth > report.max_penetration_mm) {
        report.max_penetration_mm = depth;
        report.penetration_frame = f;
        report.penetration_point = std::string(kSiteNames[s]);
      }
      const double drift = std::abs(
          (m.site_positions[s] - m.joint_positions[Index(kSiteJoints[s])]).norm() - site_bone[s]);
      if (drift > report.max_bone_drift_m) {
        report.max_bone_drift_m = drift;
        report.bone_drift_joint = std::string(kSiteNames[s]);
      }
    }
  }

  // stored positions and CoM agree with the rotations and the masses (a file edited by hand or
  // by another tool may not)
  for (int f = 0; f < n; ++f) {
    const ClipFrame& frame = clip.frames[f];
    ModelPose fk;
    ForwardKinematics(sk, frame.pose, &fk);
    for (int j = 0; j < kJointCount; ++j) {
      const double e = (fk.joint_positions[j] - frame.model.joint_positions[j]).norm();
      if (e > report.max_fk_error_m) {
        report.max_fk_error_m = e;
        report.fk_error_point = std::string(kJointNames[j]);
        report.fk_error_frame = f;
      }
    }
    for (int s = 0; s < kSiteCount; ++s) {
      const double e = (fk.site_positions[s] - frame.model.site_positions[s]).norm();
      if (e > report.max_fk_error_m) {
        report.max_fk_error_m = e;
        report.fk_error_point = std::string(kSiteNames[s]);
        report.fk_error_frame = f;
      }
    }
    const double e = (CenterOfMass(sk, fk) - frame.com).norm();
    if (e > report.max_com_error_m || std::isnan(e)) {
      report.max_com_error_m = e;
      report.com_error_frame = f;
    }
  }

  // CoM over the support in quasi-static motions (frames shared by two motions count once)
  std::vector<bool> quasi_static(n, false);
  for (const MotionRecord& motion : clip.motions) {
    if (!motion.quasi_static) continue;
    for (int f = std::max(0, motion.first_frame); f <= motion.last_frame && f < n; ++f) quasi_static[f] = true;
  }
  {
    for (int f = 0; f < n; ++f) {
      if (!quasi_static[f]) continue;
      const ClipFrame& frame = clip.frames[f];
      ++report.quasi_static_frames;
      const double outside = SupportDistance(sk, frame, Ground(frame.com)) * 1000.0;
      if (outside > report.max_com_outside_mm) {
        report.max_com_outside_mm = outside;
        report.com_outside_frame = f;
      }
    }
  }

  // dynamic balance: the ZMP of each motion over its own frames (no derivative crosses a join)
  {
    report.zmp_points = ComputeZmp(clip);
    const std::vector<double> distance = ZmpSupportDistance(clip, report.zmp_points);
    report.zmp_distance_mm.resize(distance.size());
    for (std::size_t f = 0; f < distance.size(); ++f) report.zmp_distance_mm[f] = distance[f] * 1000.0;
    std::vector<ZmpMotionResult> results;
    std::vector<bool> dynamic(n, false);
    auto check_range = [&](const std::string& name, int first, int last, bool is_dynamic) {
      ZmpMotionResult r;
      r.motion = name;
      r.first_frame = first;
      r.last_frame = last;
      r.dynamic = is_dynamic;
      const std::vector<double> d = ZmpSupportDistance(clip, ComputeZmpRange(clip, first, last), first);
      for (std::size_t i = 0; i < d.size(); ++i) {
        const int f = first + int(i);
        if (std::isinf(d[i])) {
          ++r.unsupported_frames;
        } else if (std::isnan(d[i])) {
          if (clip.frames[f].contacts == 0) {
            ++r.unsupported_frames;
          } else if (r.undefined_frames++ == 0) {
            r.first_undefined_frame = f;
          }
        } else {
          ++r.checked_frames;
          const double mm = std::max(0.0, d[i] * 1000.0);
          if (mm > thresholds.zmp_outside_mm) ++r.over_limit_frames;
          if (mm > r.max_outside_mm) {
            r.max_outside_mm = mm;
            r.frame = f;
          }
        }
      }
      if (is_dynamic) {
        for (int f = first; f <= last; ++f) dynamic[f] = true;
        if (r.max_outside_mm > report.max_zmp_outside_mm) {
          report.max_zmp_outside_mm = r.max_outside_mm;
          report.zmp_outside_frame = r.frame;
        }
      }
      results.push_back(r);
    };
    if (clip.motions.empty()) {
      if (n > 0) check_range("", 0, n - 1, false);
    }
    for (const MotionRecord& motion : clip.motions) {
      const int first = std::max(0, motion.first_frame), last = std::min(n - 1, motion.last_frame);
      if (first > last) continue;
      check_range(motion.motion, first, last, motion.dynamic);
    }
    report.zmp = std::move(results);
    report.dynamic_frames = int(std::count(dynamic.begin(), dynamic.end(), true));
  }

  // range of motion
  for (const RomLimit& limit : RomLimits()) {
    const int j = Index(limit.joint);
    RomViolation worst;
    double worst_excess = 0.0;
    for (int f = 0; f < n; ++f) {
      const double angle = AnatomicalAngleDegrees(limit.joint, clip.frames[f].pose.rotations[j]);
      const double excess = std::max(limit.min_degrees - angle, angle - limit.max_degrees);
      if (excess > thresholds.rom_tolerance_deg && excess > worst_excess) {
        worst_excess = excess;
        worst = RomViolation{std::string(kJointNames[j]), std::string(limit.movement), f, angle,
                             limit.min_degrees, limit.max_degrees};
      }
    }
    if (worst_excess > 0.0) report.rom_violations.push_back(worst);
  }

  // CoM targets at keyframes
  for (const MotionRecord& motion : clip.motions) {
    for (const ComTarget& target : motion.com_targets) {
      if (target.frame < 0 || target.frame >= n) continue;
      const Vec3& com = clip.frames[target.frame].com;
      report.com_targets.push_back(ComTargetResult{
          motion.motion, target.keyframe, target.description, target.frame,
          (Ground(com) - Ground(target.point)).norm() * 1000.0});
    }
  }

  // verdicts
  auto fail = [&](std::string s) { report.failures.push_back(std::move(s)); };
  if (!(report.max_skate_mm <= thresholds.skate_mm)) {
    fail("foot skate " + FormatFixed(report.max_skate_mm, 3) + " mm at " + report.skate_site +
         ", frame " + std::to_string(report.skate_frame) + " (limit " + FormatNumber(thresholds.skate_mm) + " mm)");
  }
  if (!(report.max_penetration_mm <= thresholds.penetration_mm)) {
    fail("floor penetration " + FormatFixed(report.max_penetration_mm, 3) + " mm at " +
         report.penetration_point + ", frame " + std::to_string(report.penetration_frame) +
         " (limit " + FormatNumber(thresholds.penetration_mm) + " mm)");
  }
  if (!(report.max_bone_drift_m <= thresholds.bone_drift_m)) {
    fail("bone length drift " + FormatNumber(report.max_bone_drift_m) + " m at " +
         report.bone_drift_joint + " (limit " + FormatNumber(thresholds.bone_drift_m) + " m)");
  }
  if (!(report.max_fk_error_m <= thresholds.consistency_m)) {
    fail("stored position of " + report.fk_error_point + " at frame " + std::to_string(report.fk_error_frame) +
         " is " + FormatNumber(report.max_fk_error_m) + " m from the forward kinematics of the rotations (limit " +
         FormatNumber(thresholds.consistency_m) + " m)");
  }
  if (!(report.max_com_error_m <= thresholds.consistency_m)) {
    fail("stored centre of mass at frame " + std::to_string(report.com_error_frame) + " is " +
         FormatNumber(report.max_com_error_m) + " m from the centre of the segment masses (limit " +
         FormatNumber(thresholds.consistency_m) + " m)");
  }
  if (!(report.max_com_outside_mm <= thresholds.com_outside_mm)) {
    fail("centre of mass " + FormatFixed(report.max_com_outside_mm, 3) +
         " mm outside the support at frame " + std::to_string(report.com_outside_frame) +
         " (limit " + FormatNumber(thresholds.com_outside_mm) + " mm)");
  }
  for (const ZmpMotionResult& z : report.zmp) {
    if (!z.dynamic) continue;
    if (!(z.max_outside_mm <= thresholds.zmp_outside_mm)) {
      fail(z.motion + ": zero-moment point " + FormatFixed(z.max_outside_mm, 3) + " mm outside the support at frame " +
           std::to_string(z.frame) + " (" + std::to_string(z.over_limit_frames) + " frames over the limit " +
           FormatNumber(thresholds.zmp_outside_mm) + " mm)");
    }
    if (z.undefined_frames > 0) {
      fail(z.motion + ": no zero-moment point at frame " + std::to_string(z.first_undefined_frame) + " (" +
           std::to_string(z.undefined_frames) + " frames): the body falls faster than gravity while a contact is planted");
    }
  }
  for (const RomViolation& v : report.rom_violations) {
    fail(v.joint + " " + v.movement + " " + FormatFixed(v.angle_degrees, 2) + " deg at frame " +
         std::to_string(v.frame) + " is outside [" + FormatNumber(v.min_degrees) + ", " +
         FormatNumber(v.max_degrees) + "] deg");
  }
  for (const ComTargetResult& t : report.com_targets) {
    if (!(t.distance_mm <= thresholds.com_target_mm)) {
      fail(t.motion + " " + t.keyframe + ": centre of mass " + FormatFixed(t.distance_mm, 3) +
           " mm from its target (" + t.description + "; limit " + FormatNumber(thresholds.com_target_mm) + " mm)");
    }
  }
  return report;
}

}  // namespace imhap
