#include "imhap/scene/collision.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <tuple>

namespace imhap {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// a model point of a pose: a joint position, then the sites
const Vec3& PointOf(const ModelPose& pose, int point) {
  return point < kJointCount ? pose.joint_positions[point] : pose.site_positions[point - kJointCount];
}

// the cylinder radius of a segment, clamped
double SegmentRadius(double mass, double span) {
  const double upper = std::min(kMaxCapsuleRadius, kMaxRadiusPerLength * span);
  const double r = std::sqrt(std::max(mass, 0.0) / (kBodyDensity * kPi * span));
  return std::clamp(r, kMinCapsuleRadius, std::max(kMinCapsuleRadius, upper));
}

// a box ready for many queries: its yaw as cosine and sine, half extents and world bounds
struct PreparedBox {
  Vec3 center = Vec3::Zero();
  Vec3 half = Vec3::Zero();
  double cos_yaw = 1.0, sin_yaw = 0.0;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // world axis-aligned bounds

  explicit PreparedBox(const Box& box)
      : center(box.center), half(0.5 * box.size.cwiseAbs()), cos_yaw(std::cos(box.yaw)), sin_yaw(std::sin(box.yaw)) {
    // the yawed footprint's extents along world x and z
    const double ex = std::abs(cos_yaw) * half.x() + std::abs(sin_yaw) * half.z();
    const double ez = std::abs(sin_yaw) * half.x() + std::abs(cos_yaw) * half.z();
    lo = center - Vec3(ex, half.y(), ez);
    hi = center + Vec3(ex, half.y(), ez);
  }
  // world to box frame: the inverse of YawRotation(yaw) about the centre
  Vec3 ToLocal(const Vec3& p) const {
    const Vec3 w = p - center;
    return Vec3(cos_yaw * w.x() - sin_yaw * w.z(), w.y(), sin_yaw * w.x() + cos_yaw * w.z());
  }
  Vec3 ToWorld(const Vec3& q) const {
    return center + Vec3(cos_yaw * q.x() + sin_yaw * q.z(), q.y(), -sin_yaw * q.x() + cos_yaw * q.z());
  }
};

// signed distance of a point in the box frame to the box of half extents h
double LocalPointDistance(const Vec3& p, const Vec3& h) {
  const double qx = std::abs(p.x()) - h.x(), qy = std::abs(p.y()) - h.y(), qz = std::abs(p.z()) - h.z();
  const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0), oz = std::max(qz, 0.0);
  return std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max({qx, qy, qz}), 0.0);
}

// least signed distance from the segment a + t d, t in [0, 1], to the box of half extents h (box
// frame); writes the parameter where it is reached
double LocalSegmentDistance(const Vec3& a, const Vec3& d, const Vec3& h, double* t_best) {
  // clip the segment to the box's slabs: [t0, t1] is the part inside
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3 && t0 <= t1; ++i) {
    if (d[i] == 0.0) {
      if (std::abs(a[i]) > h[i]) t0 = 2.0;
      continue;
    }
    double lo = (-h[i] - a[i]) / d[i], hi = (h[i] - a[i]) / d[i];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
  }

  if (t0 <= t1) {
    // inside: the distance is the largest of the six face functions s (a_i + d_i t) - h_i, a
    // convex piecewise linear function whose least value is at an end or where two faces cross
    std::array<double, 6> c{}, m{};
    for (int i = 0; i < 3; ++i) {
      c[2 * i] = a[i] - h[i], m[2 * i] = d[i];
      c[2 * i + 1] = -a[i] - h[i], m[2 * i + 1] = -d[i];
    }
    auto inside = [&](double t) {
      double f = c[0] + m[0] * t;
      for (int k = 1; k < 6; ++k) f = std::max(f, c[k] + m[k] * t);
      return f;
    };
    double best = inside(t0), best_t = t0;
    if (const double f = inside(t1); f < best) best = f, best_t = t1;
    for (int k = 0; k < 6; ++k) {
      for (int l = k + 1; l < 6; ++l) {
        const double slope = m[k] - m[l];
        if (slope == 0.0) continue;
        const double t = (c[l] - c[k]) / slope;
        if (t > t0 && t < t1) {
          if (const double f = inside(t); f < best) best = f, best_t = t;
        }
      }
    }
    *t_best = best_t;
    return best;
  }

  // outside: the squared distance is sum_i max(|a_i + d_i t| - h_i, 0)^2, convex and quadratic
  // between the parameters where the segment crosses a face plane
  std::array<double, 8> cuts{};
  int n = 0;
  cuts[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) continue;
    for (const double plane : {-h[i], h[i]}) {
      const double t = (plane - a[i]) / d[i];
      if (!(t > 0.0 && t < 1.0)) continue;
      // insertion keeps them sorted (at most six)
      int k = n++;
      for (; cuts[k - 1] > t; --k) cuts[k] = cuts[k - 1];
      cuts[k] = t;
    }
  }
  cuts[n++] = 1.0;
  double best = kInfinity, best_t = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    const double u = cuts[k], v = cuts[k + 1];
    // the faces the points of (u, v) are beyond, and the quadratic's minimum there
    const double mid = 0.5 * (u + v);
    double qa = 0.0, qb = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double p = a[i] + d[i] * mid;
      if (p > h[i]) {
        qa += d[i] * d[i], qb += d[i] * (a[i] - h[i]);
      } else if (p < -h[i]) {
        qa += d[i] * d[i], qb += d[i] * (a[i] + h[i]);
      }
    }
    const double t = qa > 0.0 ? std::clamp(-qb / qa, u, v) : u;
    const double f = LocalPointDistance(a + t * d, h);
    if (f < best) best = f, best_t = t;
  }
  *t_best = best_t;
  return best;
}

// the box frame's segment and its bounds: a lower bound of its distance to the box (-infinity
// when the bounds overlap the box)
double LocalSegmentLowerBound(const Vec3& a, const Vec3& b, const Vec3& h) {
  double gap2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max(std::min(a[i], b[i]) - h[i], -h[i] - std::max(a[i], b[i]));
    if (g > 0.0) gap2 += g * g;
  }
  return gap2 > 0.0 ? std::sqrt(gap2) : -kInfinity;
}

// distance between two world axis-aligned boxes, -infinity when they overlap
double AabbGap(const Vec3& lo1, const Vec3& hi1, const Vec3& lo2, const Vec3& hi2) {
  double gap2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max(lo1[i] - hi2[i], lo2[i] - hi1[i]);
    if (g > 0.0) gap2 += g * g;
  }
  return gap2 > 0.0 ? std::sqrt(gap2) : -kInfinity;
}

bool IsExempt(const std::vector<std::pair<int, int>>& ranges, int frame) {
  for (const auto& [first, last] : ranges) {
    if (frame >= first && frame <= last) return true;
  }
  return false;
}

// true when the ranges exempt every frame of [first, last]
bool CoversAll(const std::vector<std::pair<int, int>>& ranges, int first, int last) {
  for (int f = first; f <= last; ++f) {
    if (!IsExempt(ranges, f)) return false;
  }
  return true;
}

}  // namespace

CapsuleModel MakeCapsuleModel(const Skeleton& skeleton) {
  ModelPose rest;
  ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
  const double foot_radius = std::clamp(kFootRadiusPerBreadth * skeleton.foot_breadth, kMinCapsuleRadius,
                                        kMaxCapsuleRadius);

  CapsuleModel model;
  model.segments.reserve(kMaxCapsules);
  // one segment from model point `from` to `to`; `shorten` pulls the `to` end in by the radius,
  // `foot` uses the foot radius and lifts the ends off the floor
  auto add = [&](Joint joint, int from, int to, bool shorten, bool foot) {
    const Vec3& p = PointOf(rest, from);
    const Vec3& q = PointOf(rest, to);
    const double span = (q - p).norm();
    if (span < 1e-3) return;  // no volume
    CapsuleSegment s;
    s.segment = kSegmentNames[Index(joint)];
    s.joint = joint;
    s.radius = foot ? foot_radius : SegmentRadius(skeleton.segment_mass[Index(joint)], span);
    s.a = CapsuleEnd{from, from, 0.0, Vec3::Zero()};
    s.b = CapsuleEnd{to, from, shorten ? std::min(1.0, s.radius / span) : 0.0, Vec3::Zero()};
    if (foot) {
      // rest frames are parallel to the world: +Y of the joint is up at rest
      for (CapsuleEnd* e : {&s.a, &s.b}) {
        const Vec3 rest_end = PointOf(rest, e->point) + e->along * (PointOf(rest, e->toward) - PointOf(rest, e->point));
        e->offset = Vec3(0.0, std::max(0.0, s.radius - rest_end.y()), 0.0);
      }
    }
    model.segments.push_back(s);
  };

  // the pelvis across the hips, then each leg, the trunk and head, each arm (joint order)
  add(Joint::kSacroiliac, ModelPoint(Joint::kLHip), ModelPoint(Joint::kRHip), false, false);
  for (const auto& [hip, knee, ankle, ball, toe] :
       {std::array<int, 5>{ModelPoint(Joint::kLHip), ModelPoint(Joint::kLKnee), ModelPoint(Joint::kLTalocrural),
                           ModelPoint(Joint::kLMetatarsophalangeal), ModelPoint(Site::kLToeTip)},
        std::array<int, 5>{ModelPoint(Joint::kRHip), ModelPoint(Joint::kRKnee), ModelPoint(Joint::kRTalocrural),
                           ModelPoint(Joint::kRMetatarsophalangeal), ModelPoint(Site::kRToeTip)}}) {
    add(Joint(hip), hip, knee, false, false);
    add(Joint(knee), knee, ankle, false, false);
    add(Joint(ankle), ankle, ball, false, true);
    add(Joint(ball), ball, toe, true, true);
  }
  add(Joint::kVl5, ModelPoint(Joint::kVl5), ModelPoint(Joint::kSkullbase), true, false);
  add(Joint::kSkullbase, ModelPoint(Joint::kSkullbase), ModelPoint(Site::kSkullTip), true, false);
  for (const auto& [shoulder, elbow, wrist, tip] :
       {std::array<int, 4>{ModelPoint(Joint::kLShoulder), ModelPoint(Joint::kLElbow), ModelPoint(Joint::kLRadiocarpal),
                           ModelPoint(Site::kLHandTip)},
        std::array<int, 4>{ModelPoint(Joint::kRShoulder), ModelPoint(Joint::kRElbow), ModelPoint(Joint::kRRadiocarpal),
                           ModelPoint(Site::kRHandTip)}}) {
    add(Joint(shoulder), shoulder, elbow, false, false);
    add(Joint(elbow), elbow, wrist, false, false);
    add(Joint(wrist), wrist, tip, true, false);
  }
  return model;
}

void PoseCapsules(const CapsuleModel& model, const ModelPose& pose, std::span<Capsule> out) {
  assert(int(out.size()) == model.size() && "imhap: PoseCapsules needs one output capsule per model segment");
  auto end = [&](const CapsuleSegment& s, const CapsuleEnd& e) {
    Vec3 p = PointOf(pose, e.point);
    if (e.along != 0.0) p += e.along * (PointOf(pose, e.toward) - p);
    if (e.offset.squaredNorm() != 0.0) p += pose.joint_orientations[Index(s.joint)] * e.offset;
    return p;
  };
  for (int i = 0; i < model.size(); ++i) {
    const CapsuleSegment& s = model.segments[i];
    out[i].a = end(s, s.a);
    out[i].b = end(s, s.b);
    out[i].radius = s.radius;
  }
}

double BodyHalfWidth(const CapsuleModel& model, const Skeleton& skeleton) {
  ModelPose rest;
  ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
  std::array<Capsule, kMaxCapsules> capsules;
  const std::span<Capsule> posed(capsules.data(), model.size());
  PoseCapsules(model, rest, posed);
  const double mid = rest.joint_positions[Index(Joint::kHumanoidRoot)].x();
  double half = 0.0;
  for (const Capsule& c : posed) {
    half = std::max(half, std::max(std::abs(c.a.x() - mid), std::abs(c.b.x() - mid)) + c.radius);
  }
  return half;
}

double CapsulesTop(std::span<const Capsule> capsules) {
  double top = -kInfinity;
  for (const Capsule& c : capsules) top = std::max(top, std::max(c.a.y(), c.b.y()) + c.radius);
  return top;
}

double PointBoxDistance(const Vec3& point, const Box& box) {
  const PreparedBox prepared(box);
  return LocalPointDistance(prepared.ToLocal(point), prepared.half);
}

double CapsuleBoxDistance(const Capsule& capsule, const Box& box, Vec3* closest_axis_point) {
  const PreparedBox prepared(box);
  const Vec3 a = prepared.ToLocal(capsule.a);
  const Vec3 d = prepared.ToLocal(capsule.b) - a;
  double t = 0.0;
  const double distance = LocalSegmentDistance(a, d, prepared.half, &t);
  if (closest_axis_point != nullptr) *closest_axis_point = capsule.a + t * (capsule.b - capsule.a);
  return distance - capsule.radius;
}

CollisionReport CheckClipCollisions(const Clip& clip, std::span<const CollisionObject> objects, double margin) {
  return CheckClipCollisions(clip, MakeCapsuleModel(clip.skeleton), objects, margin);
}

void MergeCollisionReport(CollisionReport* report, const CollisionReport& later) {
  if (later.frame >= 0 && (report->frame < 0 || later.min_distance < report->min_distance)) {
    report->min_distance = later.min_distance;
    report->frame = later.frame;
    report->segment = later.segment;
    report->object = later.object;
  }
  report->frames_below_margin += later.frames_below_margin;
  if (report->first_frame_below_margin < 0) report->first_frame_below_margin = later.first_frame_below_margin;
}

CollisionReport CheckClipCollisions(const Clip& clip, const CapsuleModel& model,
                                    std::span<const CollisionObject> objects, double margin, int first_frame,
                                    int last_frame, double known_min) {
  CollisionReport report;
  const int frame_count = last_frame < 0 ? int(clip.frames.size()) : std::min(int(clip.frames.size()), last_frame + 1);
  const int object_count = int(objects.size());
  const int capsule_count = model.size();
  if (frame_count == 0 || object_count == 0 || capsule_count == 0) return report;

  std::vector<PreparedBox> boxes;
  boxes.reserve(object_count);
  for (const CollisionObject& o : objects) boxes.emplace_back(o.box);

  // frames in blocks: the block's bounds against each object skip most pairs at once
  constexpr int kBlock = 16;
  std::array<Capsule, kBlock * kMaxCapsules> capsules;
  std::array<Vec3, kBlock> frame_lo, frame_hi;
  std::array<bool, kBlock> below{};
  std::vector<std::pair<double, int>> order;  // (block gap, object)
  std::vector<double> gaps(std::size_t(object_count), 0.0);

  // the best so far, with its place as (frame, object, capsule) for ties
  // (a minimum known from other frames bounds the search: only what beats it is placed)
  double best = known_min;
  int best_frame = -1, best_object = -1, best_capsule = -1;
  auto take = [&](double distance, int frame, int object, int capsule) {
    if (distance < best || (best_frame >= 0 && distance == best &&
                            std::tie(frame, object, capsule) < std::tie(best_frame, best_object, best_capsule))) {
      best = distance, best_frame = frame, best_object = object, best_capsule = capsule;
    }
  };

  for (int first = std::max(0, first_frame); first < frame_count; first += kBlock) {
    const int count = std::min(kBlock, frame_count - first);
    // pose the block's frames, each frame's bounds and the block's
    Vec3 block_lo = Vec3::Constant(kInfinity), block_hi = Vec3::Constant(-kInfinity);
    for (int k = 0; k < count; ++k) {
      const std::span<Capsule> posed(&capsules[k * kMaxCapsules], capsule_count);
      PoseCapsules(model, clip.frames[first + k].model, posed);
      Vec3 lo = Vec3::Constant(kInfinity), hi = Vec3::Constant(-kInfinity);
      for (const Capsule& c : posed) {
        const Vec3 r = Vec3::Constant(c.radius);
        lo = lo.cwiseMin(c.a.cwiseMin(c.b) - r);
        hi = hi.cwiseMax(c.a.cwiseMax(c.b) + r);
      }
      frame_lo[k] = lo, frame_hi[k] = hi;
      block_lo = block_lo.cwiseMin(lo), block_hi = block_hi.cwiseMax(hi);
      below[k] = false;
    }

    // nearest objects first, so that the minimum tightens early: the nearest one alone, then, in
    // order of their gaps, only those whose gap can still beat the minimum or the margin (the
    // report does not depend on the order: it is the least (distance, frame, object, capsule),
    // and a pair is skipped only when its lower bound shows it cannot matter)
    int nearest = -1;
    double nearest_gap = kInfinity;
    for (int o = 0; o < object_count; ++o) {
      gaps[o] = AabbGap(block_lo, block_hi, boxes[o].lo, boxes[o].hi);
      if (nearest < 0 || gaps[o] < nearest_gap) nearest = o, nearest_gap = gaps[o];
    }
    auto check_object = [&](double block_gap, int o) {
      if (block_gap > best && block_gap >= margin) return;  // (no pair of it can matter)
      const std::vector<std::pair<int, int>>& exempt = objects[o].exempt_frames;
      if (!exempt.empty() && CoversAll(exempt, first, first + count - 1)) return;
      const PreparedBox& box = boxes[o];
      for (int k = 0; k < count; ++k) {
        const int frame = first + k;
        if (!exempt.empty() && IsExempt(exempt, frame)) continue;
        // a pair is needed when it may beat the minimum or decide the frame's margin
        auto needed = [&](double lower_bound) { return lower_bound <= best || (lower_bound < margin && !below[k]); };
        if (!needed(AabbGap(frame_lo[k], frame_hi[k], box.lo, box.hi))) continue;
        for (int i = 0; i < capsule_count; ++i) {
          const Capsule& c = capsules[k * kMaxCapsules + i];
          const Vec3 a = box.ToLocal(c.a), b = box.ToLocal(c.b);
          if (!needed(LocalSegmentLowerBound(a, b, box.half) - c.radius)) continue;
          double t = 0.0;
          const double distance = LocalSegmentDistance(a, b - a, box.half, &t) - c.radius;
          below[k] |= distance < margin;
          take(distance, frame, o, i);
        }
      }
    };
    check_object(nearest_gap, nearest);
    order.clear();
    for (int o = 0; o < object_count; ++o) {
      if (o != nearest && (gaps[o] <= best || gaps[o] < margin)) order.push_back({gaps[o], o});
    }
    std::sort(order.begin(), order.end());
    for (const auto& [block_gap, o] : order) check_object(block_gap, o);
    for (int k = 0; k < count; ++k) {
      if (!below[k]) continue;
      ++report.frames_below_margin;
      if (report.first_frame_below_margin < 0) report.first_frame_below_margin = first + k;
    }
  }

  if (best_frame >= 0) {
    report.min_distance = best;
    report.frame = best_frame;
    report.segment = std::string(model.segments[best_capsule].segment);
    report.object = objects[best_object].name;
  }
  return report;
}

std::vector<CollisionObject> SceneCollisionObjects(const Scene& scene, const Clip& clip) {
  std::vector<CollisionObject> objects;
  for (const Obstacle& obstacle : scene.obstacles) objects.push_back({obstacle.name, obstacle.box, {}});

  // each seated motion's chair: the clip chair nearest to the sitting bones when seated
  struct SeatedMotion {
    int first_frame, last_frame;
    const Chair* chair;
  };
  std::vector<SeatedMotion> seated;
  for (std::size_t index = 0; index < clip.motions.size(); ++index) {
    const MotionRecord& m = clip.motions[index];
    const bool stand_up = m.motion == "stand-up", sit_down = m.motion == "sit-down";
    if (!(stand_up || sit_down) || clip.chairs.empty()) continue;
    const int frame = stand_up ? m.first_frame : m.last_frame;
    if (frame < 0 || frame >= int(clip.frames.size())) continue;
    const ModelPose& pose = clip.frames[frame].model;
    const Vec3 bones = 0.5 * (pose.site_positions[Index(Site::kLIschialTuberosity)] +
                              pose.site_positions[Index(Site::kRIschialTuberosity)]);
    const Chair* nearest = &clip.chairs.front();
    for (const Chair& c : clip.chairs) {
      if ((c.seat_front - bones).squaredNorm() < (nearest->seat_front - bones).squaredNorm()) nearest = &c;
    }
    // the way to the seat and away from it brushes it too: the turn on the spot in front of it and
    // the straight walk up to it before sitting down (the toes come under its front edge), the same
    // after standing up
    int first = m.first_frame, last = m.last_frame;
    const auto near_seat = [&](std::size_t k) { return clip.motions[k].motion == "turn" || clip.motions[k].motion == "walk"; };
    for (std::size_t k = index; sit_down && k > 0 && near_seat(k - 1); --k) {
      first = clip.motions[k - 1].first_frame;
      if (clip.motions[k - 1].motion == "walk") break;
    }
    for (std::size_t k = index + 1; stand_up && k < clip.motions.size() && near_seat(k); ++k) {
      last = clip.motions[k].last_frame;
      if (clip.motions[k].motion == "walk") break;
    }
    seated.push_back({first, last, nearest});
  }

  for (const SceneChair& chair : scene.chairs) {
    // the frames in which the clip sits on this chair
    std::vector<std::pair<int, int>> exempt;
    const Vec2 front = chair.front_edge();
    for (const SeatedMotion& s : seated) {
      const Vec3& p = s.chair->seat_front;
      if ((Vec2(p.x(), p.z()) - front).norm() <= 0.05 && std::abs(p.y() - chair.seat_height) <= 0.01) {
        exempt.emplace_back(s.first_frame, s.last_frame);
      }
    }
    objects.push_back({chair.name, chair.seat_box(), exempt});
    if (chair.back_height > 0.0) objects.push_back({chair.name + " backrest", chair.back_box(), exempt});
  }
  return objects;
}

}  // namespace imhap
