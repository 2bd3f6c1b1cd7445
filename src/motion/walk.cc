#include "imhap/motion/walk.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "gait.h"
#include "natural_walk.h"
#include "imhap/core/curves.h"
#include "imhap/core/format.h"
#include "imhap/core/leg_ik.h"
#include "imhap/core/rom.h"

namespace imhap {
namespace {

using detail::FootGeometry;
using detail::FootPose;
using detail::SagittalRig;

constexpr std::string_view kFeet[] = {"left", "right"};

constexpr ParamSpec kSpecs[] = {
    {"steps", ParamKind::kInteger, "", 4, 1, 200, "steps forward (heel strikes); a closing step then brings the feet together"},
    {"step_length", ParamKind::kNumber, "m", 0.65, 0.05, 1.5, "heel print to the other foot's heel print (the base of the K2 triangle)"},
    {"step_height", ParamKind::kNumber, "m", 0.08, 0.02, 0.5, "swing heel above its standing height at K1"},
    {"forward_angle", ParamKind::kNumber, "deg", 8.0, 0.0, 45.0, "stance leg ahead of the vertical at K1 (heel-to-hip line)"},
    {"backward_angle", ParamKind::kNumber, "deg", 12.0, 0.0, 45.0, "front leg behind the vertical at K3 (heel-to-hip line)"},
    {"cadence", ParamKind::kNumber, "steps/min", 110.0, 20.0, 200.0, "steps per minute"},
    {"double_support", ParamKind::kNumber, "", 0.2, 0.05, 0.6, "fraction of each step's time with both feet down (P3)"},
    {"lead", ParamKind::kChoice, "", 0.0, 0.0, 1.0, "the foot that steps first", kFeet},
    {"arm_swing", ParamKind::kNumber, "deg", 0.0, 0.0, 45.0, "counter-swing of the arms, amplitude at the shoulder (0 = hanging, the paper)"},
    {"pelvic_rotation", ParamKind::kNumber, "deg", 0.0, 0.0, 15.0, "pelvis yaw toward the swing leg, amplitude (0 = the paper)"},
    {"pelvic_list", ParamKind::kNumber, "deg", 0.0, 0.0, 10.0, "pelvis roll, the swing side dropping, amplitude (0 = the paper)"},
    {"lateral_sway", ParamKind::kNumber, "m", 0.0, 0.0, 0.08, "pelvis sideways toward the stance foot, amplitude (0 = the paper)"},
};

// Winter's peak stance dorsiflexion: past it the heel rises
constexpr double kHeelOffDorsiflexion = DegreesToRadians(10.0);

Error Infeasible(std::string message) { return MakeError(ErrorCode::kInfeasible, "walk: " + std::move(message)); }

// how a phase moves the hip along its stance circle
enum class Timing { kConstant, kEaseIn, kEaseOut, kStill };

// the swing foot's path: its heel on a straight line, its pitch
struct Swing {
  Vec2 heel0 = Vec2::Zero(), heel1 = Vec2::Zero();
  double pitch0 = 0.0, pitch1 = 0.0;
  Easing heel_easing = Easing::kLinear;
  // how much of the easing is applied, 1 = all of it: the hip moves on its arc meanwhile, and a
  // foot that slows down too much near heel strike (or starts too slowly at toe off) would fall
  // out of the leg's reach, so the generator lowers this until the leg reaches at every frame
  double ease_weight = 1.0;
  int quartic = 0;  // 1: in (from standing), 2: out (to standing), instead of heel_easing
  bool lift_off = false;    // pitch falls from pitch0 fast (toes leave the floor first)
  bool touch_down = false;  // the last frame is in contact
  std::uint32_t start_contacts = 0, end_contacts = 0;
};

struct Phase {
  std::string name;
  int frames = 1;
  int stance = 0;             // side whose heel print centres the hip's circle
  double stance_ankle = 0.0;  // its footprint (ankle z)
  double angle0 = 0.0, angle1 = 0.0;
  Timing timing = Timing::kConstant;
  int other_mode = 0;         // 0 swing, 1 planted on a print (double support)
  double other_ankle = 0.0;   // its footprint when planted
  Swing swing;
  std::string end_keyframe;
};

struct Gait {
  const SagittalRig* rig;
  const FootGeometry* foot;
  double leg = 0.0;       // L
  double standing = 0.0;  // heel-to-hip angle when standing
  Vec2 heel_offset_hip = Vec2::Zero();

  Vec2 HeelPrint(double ankle_z) const { return Vec2(ankle_z, foot->ankle_height) + foot->heel; }
  Vec2 HipOn(double ankle_z, double angle) const {
    double s, c;
    SinCos(angle, &s, &c);
    return HeelPrint(ankle_z) + leg * Vec2(s, c);
  }
  // the stance foot on its print under a hip at `angle` on its circle
  FootPose Stance(double ankle_z, double angle, const Vec2& hip, TwoLinkSolution* leg) const {
    if (angle < standing) {
      // the straight leg and the foot turn as one about the heel
      const double pitch = angle - standing;
      leg->upper_pitch = leg->lower_pitch = pitch;
      leg->reached = true;
      return detail::FootOnHeel(*foot, ankle_z, pitch);
    }
    return detail::PlantOnPrint(*rig, *foot, ankle_z, hip, kHeelOffDorsiflexion, leg);
  }
};

FootPose SwingFoot(const FootGeometry& foot, const Swing& s, double u) {
  FootPose pose;
  // a foot lifting off a straight leg (or setting down onto one) moves with the fourth power of
  // time there: the knee's travel goes as the square root of the foot's, so it starts (ends) at
  // rest too
  const double eased = s.quartic == 1 ? u * u * u * u
                       : s.quartic == 2 ? 1.0 - (1.0 - u) * (1.0 - u) * (1.0 - u) * (1.0 - u)
                                        : Ease(s.heel_easing, u);
  const double e = u + s.ease_weight * (eased - u);
  const Vec2 heel = s.heel0 + e * (s.heel1 - s.heel0);
  if (s.lift_off) {
    // the foot levels off quickly and the toes stay level, so they leave the floor at once
    const double w = (1.0 - u) * (1.0 - u);
    pose.pitch = s.pitch1 + (s.pitch0 - s.pitch1) * w;
    pose.toe_pitch = s.pitch1 * (1.0 - w);
  } else {
    pose.pitch = s.pitch0 + (s.pitch1 - s.pitch0) * e;
    pose.toe_pitch = pose.pitch;
  }
  pose.ankle = heel - detail::RotatePitch(foot.heel, pose.pitch);
  pose.contacts = u <= 0.0 ? s.start_contacts : (u >= 1.0 && s.touch_down) ? s.end_contacts : 0u;
  return pose;
}

// a swinging foot hangs from its shank: where its planned pitch would bend the ankle up beyond
// kSwingDorsiflexion the foot tips down about its heel (which stays on its line) to that angle;
// where that would put the toes within kToeClearance of the floor the ankle bends up further, up
// to kSwingDorsiflexionMax
constexpr double kSwingDorsiflexion = DegreesToRadians(15.0);
constexpr double kSwingDorsiflexionMax = DegreesToRadians(19.5);
constexpr double kToeClearance = 0.005;
void KeepSwingAnkle(const SagittalRig& rig, const FootGeometry& foot, const Vec2& hip, FootPose* pose,
                    TwoLinkSolution* ik) {
  *ik = SolveTwoLink(hip, pose->ankle, rig.thigh, rig.shank, true);
  if (ik->lower_pitch - pose->pitch <= kSwingDorsiflexion + 1e-12) return;
  const FootPose planned = *pose;
  const Vec2 heel = detail::HeelOf(foot, planned);
  for (double limit = kSwingDorsiflexion;; limit += DegreesToRadians(0.5)) {
    *pose = planned;
    TwoLinkSolution held;
    if (!detail::HoldAnkle(rig, heel, foot.heel, hip, limit, pose, &held)) {
      *pose = planned;  // out of reach that way: keep the plan (the leg stretches toward it)
      return;
    }
    *ik = held;
    if (limit >= kSwingDorsiflexionMax - 1e-12 || detail::ToeTipOf(foot, *pose).y() >= kToeClearance) return;
  }
}

double Progress(Timing timing, double u) {
  switch (timing) {
    case Timing::kConstant:
      return u;
    case Timing::kEaseIn:
      return u * u;
    case Timing::kEaseOut:
      return 1.0 - (1.0 - u) * (1.0 - u);
    case Timing::kStill:
      return 0.0;
  }
  return u;
}

}  // namespace

std::span<const ParamSpec> WalkParams::Specs() { return kSpecs; }

WalkParams WalkParams::FromValues(std::span<const double> v) {
  WalkParams p;
  p.steps = int(v[0]);
  p.step_length = v[1];
  p.step_height = v[2];
  p.forward_angle = v[3];
  p.backward_angle = v[4];
  p.cadence = v[5];
  p.double_support = v[6];
  p.lead = int(v[7]);
  p.arm_swing = v[8];
  p.pelvic_rotation = v[9];
  p.pelvic_list = v[10];
  p.lateral_sway = v[11];
  return p;
}

std::vector<double> WalkParams::ToValues() const {
  return {double(steps), step_length, step_height, forward_angle, backward_angle, cadence, double_support,
          double(lead), arm_swing, pelvic_rotation, pelvic_list, lateral_sway};
}

double WalkLegLength(const Skeleton& skeleton) {
  const SagittalRig rig(skeleton);
  const FootGeometry foot(skeleton);
  const Vec2 hip(rig.root_to_hip.x(), rig.hip_standing_height);
  return (hip - (rig.ankle_rest + foot.heel)).norm();
}

double WalkStandingAngle(const Skeleton& skeleton) {
  const SagittalRig rig(skeleton);
  const FootGeometry foot(skeleton);
  const Vec2 hip(rig.root_to_hip.x(), rig.hip_standing_height);
  return detail::PitchAngleOf(hip - (rig.ankle_rest + foot.heel));
}

namespace {

Expected<Clip> Generate(const Skeleton& skeleton, const WalkParams& p, const GenerateOptions& options);

// the step lengths that work with the other parameters as given, for messages: scanned in 1 cm
// steps (two steps each), so that a range with gaps is reported as such
std::string StepLengthRange(const Skeleton& skeleton, WalkParams p, const GenerateOptions& options) {
  p.steps = std::min(p.steps, 2);  // two steps hold every kind of phase
  const double top = 2.0 * WalkLegLength(skeleton) * std::sin(DegreesToRadians(60.0));
  const detail::ScannedRange r = detail::ScanRange(0.05, top - 1e-6, 0.01, [&](double s) {
    p.step_length = s;
    return bool(Generate(skeleton, p, options));
  });
  if (r.lo < 0.0) return "no step_length works for this body with the other parameters as given";
  return std::string("for this body step_length ") + (r.gaps ? "works at some lengths between [" : "works within [") +
         FormatFixed(r.lo, 2) + ", " + FormatFixed(r.hi, 2) + "] m with the other parameters as given";
}

}  // namespace

Expected<Clip> GenerateWalk(const Skeleton& skeleton, const WalkParams& p, const GenerateOptions& options) {
  auto clip = Generate(skeleton, p, options);
  if (!clip && clip.error().code == ErrorCode::kInfeasible && clip.error().message.find("the legs differ") == std::string::npos &&
      options.suggest_ranges) {
    Error e = clip.error();
    e.message += "; " + StepLengthRange(skeleton, p, options);
    return e;
  }
  return clip;
}

namespace {

Expected<Clip> Generate(const Skeleton& skeleton, const WalkParams& p, const GenerateOptions& options) {
  const std::vector<double> values = p.ToValues();
  if (Status ranges = CheckRanges("walk", kSpecs, values); !ranges) return ranges.error();
  if (Status limbs = detail::CheckSymmetricLimbs(skeleton, "walk"); !limbs) return limbs.error();
  const SagittalRig rig(skeleton);
  const FootGeometry foot(skeleton);
  Gait g{&rig, &foot};
  g.leg = WalkLegLength(skeleton);
  g.standing = WalkStandingAngle(skeleton);

  const double S = p.step_length;
  const double L = g.leg;
  if (S >= 2.0 * L * std::sin(DegreesToRadians(60.0))) {
    return Infeasible("step_length = " + FormatNumber(S) + " m is too long for legs of L = " + FormatFixed(L, 3) +
                      " m (hip to heel): the legs would open beyond 120 deg");
  }
  const double half = std::asin(S / (2.0 * L));  // half the angle between the legs at K2
  const double fwd = DegreesToRadians(p.forward_angle), bwd = DegreesToRadians(p.backward_angle);
  const double margin = DegreesToRadians(0.1);
  auto half_range = [&](double angle) {
    return "step_length above " + FormatFixed(2.0 * L * std::sin(angle + margin), 3) + " m";
  };
  if (fwd < g.standing + margin) {
    return Infeasible("forward_angle = " + FormatNumber(p.forward_angle) + " deg must be above the standing angle of " +
                      FormatFixed(RadiansToDegrees(g.standing + margin), 1) +
                      " deg (the heel-to-hip line leans forward already when standing: the heel is behind the ankle)");
  }
  if (fwd > half - margin) {
    return Infeasible("forward_angle = " + FormatNumber(p.forward_angle) + " deg must be below half the angle between the legs at K2, " +
                      FormatFixed(RadiansToDegrees(half - margin), 1) + " deg for step_length " + FormatNumber(S) +
                      " m; use a smaller forward_angle or a " + half_range(fwd));
  }
  if (bwd > half - margin) {
    return Infeasible("backward_angle = " + FormatNumber(p.backward_angle) + " deg must be below half the angle between the legs at K2, " +
                      FormatFixed(RadiansToDegrees(half - margin), 1) + " deg for step_length " + FormatNumber(S) +
                      " m; use a smaller backward_angle or a " + half_range(bwd));
  }

  // timing: the hip turns at one speed through single support (-bwd .. half), and at its own
  // speed through double support (half .. bwd behind the front heel)
  const double step_time = 60.0 / p.cadence;
  const double single = (1.0 - p.double_support) * step_time;
  const double omega = (bwd + half) / single;
  const double fps = options.fps;
  auto frames = [&](double seconds) { return FrameIntervals(seconds, fps); };

  const int lead = p.lead, trail = 1 - lead;
  const double z0 = rig.ankle_rest.x();
  auto print = [&](int k) { return z0 + k * S; };  // footprint of step k (0: the start)
  auto side_of = [&](int k) { return k % 2 == 1 ? lead : trail; };  // foot of step k >= 1
  const double heel_y = foot.ankle_height + foot.heel.y();
  const double strike_pitch = -half - g.standing;

  std::vector<Phase> phases;
  std::vector<std::string> record_notes;
  // the toe-off pose of the rear foot, known once the K3 hip is
  auto toe_off = [&](double rear_ankle, double front_ankle) {
    const Vec2 hip = g.HipOn(front_ankle, -bwd);
    TwoLinkSolution leg;
    return detail::PlantOnPrint(rig, foot, rear_ankle, hip, kHeelOffDorsiflexion, &leg);
  };
  for (int k = 1; k <= p.steps; ++k) {
    const int swing = side_of(k), stance = 1 - swing;
    const double stance_ankle = print(k - 1);
    Swing to_k1;
    // K1: the swing foot is the front one, flat, its heel step_height up, the shank vertical
    // under a knee bent just enough for that height
    const Vec2 hip_k1 = g.HipOn(stance_ankle, fwd);
    const double lift = std::clamp(1.0 - (rig.ankle_rest.y() + p.step_height - (hip_k1.y() - rig.thigh - rig.shank)) / rig.thigh, -1.0, 1.0);
    const double ahead = rig.thigh * std::sqrt(1.0 - lift * lift);
    to_k1.heel1 = Vec2(hip_k1.x() + ahead + foot.heel.x(), heel_y + p.step_height);
    to_k1.heel_easing = Easing::kEaseIn;
    Phase p1;
    p1.stance = stance;
    p1.stance_ankle = stance_ankle;
    p1.angle1 = fwd;
    if (k == 1) {
      // start: the lead foot lifts straight up from beside the other, the hip easing in
      p1.name = "start";
      p1.angle0 = g.standing;
      p1.timing = Timing::kEaseIn;
      p1.frames = frames(std::max(2.0 * (fwd - g.standing) / omega, 0.3 * step_time));
      to_k1.heel0 = g.HeelPrint(print(0));
      to_k1.start_contacts = detail::kHeelDown | detail::kToeDown;
      to_k1.quartic = 1;
    } else {
      p1.name = "P1 K3-K1";
      p1.angle0 = -bwd;
      p1.frames = frames((fwd + bwd) / omega);
      const FootPose off = toe_off(print(k - 2), stance_ankle);
      to_k1.heel0 = detail::HeelOf(foot, off);
      to_k1.pitch0 = off.pitch;
      to_k1.lift_off = true;
    }
    p1.swing = to_k1;
    p1.end_keyframe = "K1";
    phases.push_back(p1);

    Phase p2;
    p2.name = "P2 K1-K2";
    p2.stance = stance;
    p2.stance_ankle = stance_ankle;
    p2.angle0 = fwd;
    p2.angle1 = half;
    p2.frames = frames((half - fwd) / omega);
    p2.swing.heel0 = to_k1.heel1;
    p2.swing.heel1 = g.HeelPrint(print(k));
    p2.swing.pitch1 = strike_pitch;
    p2.swing.heel_easing = Easing::kEaseOut;
    p2.swing.touch_down = true;
    p2.swing.end_contacts = detail::kHeelDown;
    p2.end_keyframe = "K2";
    phases.push_back(p2);

    Phase p3;
    p3.name = "P3 K2-K3";
    p3.stance = swing;
    p3.stance_ankle = print(k);
    p3.angle0 = -half;
    p3.angle1 = -bwd;
    p3.frames = frames(p.double_support * step_time);
    p3.other_mode = 1;
    p3.other_ankle = stance_ankle;
    p3.end_keyframe = "K3";
    phases.push_back(p3);
  }
  {
    // closing step: the trailing foot swings up beside the last one and sets down, the hip
    // easing out to standing over the last footprint
    const int n = p.steps;
    const double last = print(n);
    const FootPose off = toe_off(print(n - 1), last);
    Phase stop;
    stop.name = "stop";
    stop.stance = side_of(n);
    stop.stance_ankle = last;
    stop.angle0 = -bwd;
    stop.angle1 = g.standing;
    stop.timing = Timing::kEaseOut;
    stop.frames = frames(2.0 * (g.standing + bwd) / omega);
    stop.swing.heel0 = detail::HeelOf(foot, off);
    stop.swing.pitch0 = off.pitch;
    stop.swing.lift_off = true;
    stop.swing.heel1 = Vec2(g.HeelPrint(last).x(), heel_y + p.step_height);
    // the hip slows down here, so the foot may have to keep pace with it from the start: the
    // easing search below turns the ease-in into a fast start where the leg needs it
    stop.swing.heel_easing = Easing::kEaseIn;
    stop.end_keyframe = "K1";
    phases.push_back(stop);
    Phase close;
    close.name = "close";
    close.stance = side_of(n);
    close.stance_ankle = last;
    close.angle0 = close.angle1 = g.standing;
    close.timing = Timing::kStill;
    close.frames = frames(0.3 * step_time);
    close.swing.heel0 = stop.swing.heel1;
    close.swing.heel1 = g.HeelPrint(last);
    close.swing.heel_easing = Easing::kEaseOut;
    close.swing.quartic = 2;
    close.swing.touch_down = true;
    close.swing.end_contacts = detail::kHeelDown | detail::kToeDown;
    close.end_keyframe = "stand";
    phases.push_back(close);
  }

  // the easing each kind of swing can keep (the same for every step of that kind)
  {
    const double reach = rig.thigh + rig.shank + 1e-9;
    std::vector<std::pair<std::string, double>> found;
    for (Phase& ph : phases) {
      if (ph.other_mode != 0) continue;
      auto known = std::find_if(found.begin(), found.end(), [&](const auto& f) { return f.first == ph.name; });
      if (known != found.end()) {
        ph.swing.ease_weight = known->second;
        continue;
      }
      // from all of the easing, through none (linear), to its opposite (down to -1: a foot that
      // should ease in starts fast instead)
      double weight = 1.0;
      for (; weight > -1.05; weight -= 0.1) {
        ph.swing.ease_weight = std::max(-1.0, weight);
        bool ok = true;
        for (int i = 1; i < ph.frames && ok; ++i) {
          const double u = double(i) / ph.frames;
          const Vec2 hip = g.HipOn(ph.stance_ankle, ph.angle0 + (ph.angle1 - ph.angle0) * Progress(ph.timing, u));
          FootPose swung = SwingFoot(foot, ph.swing, u);
          ok = (hip - swung.ankle).norm() <= reach;
          if (ok) {
            // and the ankle stays inside its range as the foot hangs from the shank
            TwoLinkSolution leg;
            KeepSwingAnkle(rig, foot, hip, &swung, &leg);
            ok = leg.lower_pitch - swung.pitch <= DegreesToRadians(19.9);
          }
        }
        if (ok) break;
      }
      ph.swing.ease_weight = std::max(-1.0, weight);
      found.emplace_back(ph.name, ph.swing.ease_weight);
      if (ph.swing.ease_weight < 1.0) {
        record_notes.push_back(ph.name + ": the swing heel keeps " + FormatFixed(100.0 * ph.swing.ease_weight, 0) +
                               " % of its easing (negative: the opposite), so that the leg reaches it while the hip moves on");
      }
    }
  }

  // frames
  Clip clip;
  clip.fps = fps;
  clip.skeleton = skeleton;
  int total = 0;
  for (const Phase& ph : phases) total += ph.frames;
  if (Status budget = CheckFrameBudget("walk", total + 1, options, "fewer steps, a higher cadence"); !budget) return budget.error();
  clip.frames.reserve(total + 1);
  MotionRecord record;
  record.motion = "walk";
  record.parameters = RecordParameters(kSpecs, values);
  for (const Phase& ph : phases) {
    if (std::find(record.phases.begin(), record.phases.end(), ph.name) == record.phases.end()) record.phases.push_back(ph.name);
  }
  record.first_frame = 0;
  record.last_frame = total;
  record.end_position = Vec3(0.0, 0.0, p.steps * S);
  record.next_lead = std::string(kFeet[side_of(p.steps)]);
  record.notes.push_back("legs of L = " + FormatFixed(L, 4) + " m (hip joint centre to heel); at K2 the legs are " +
                         FormatFixed(RadiansToDegrees(2.0 * half), 3) + " deg apart");
  record.notes.insert(record.notes.end(), record_notes.begin(), record_notes.end());
  clip.keyframes.push_back({0, "stand", 0});

  // the arms swing against the legs: by arm_swing each way when the legs are furthest apart (K2),
  // in proportion to the angle between the hip-to-ankle lines
  double arm_gain = 0.0, arm_norm = 0.0;
  {
    const Vec2 hip = g.HipOn(print(0), half);
    TwoLinkSolution unused;
    const FootPose rear = detail::PlantOnPrint(rig, foot, print(0), hip, kHeelOffDorsiflexion, &unused);
    const FootPose front = detail::FootOnHeel(foot, print(1), strike_pitch);
    const double apart = PitchOfDownLink(rear.ankle - hip) - PitchOfDownLink(front.ankle - hip);
    arm_gain = DegreesToRadians(p.arm_swing) / apart;
    arm_norm = 1.0 / apart;
  }
  const bool details = p.pelvic_rotation > 0.0 || p.pelvic_list > 0.0 || p.lateral_sway > 0.0;
  const Vec3 hip_offset = RestOffsetFromRoot(skeleton, Index(Joint::kLHip));
  double ankle_x[2];
  {
    ModelPose rest;
    ForwardKinematics(skeleton, Pose::Rest(skeleton), &rest);
    ankle_x[0] = rest.joint_positions[Index(Joint::kLTalocrural)].x();
    ankle_x[1] = rest.joint_positions[Index(Joint::kRTalocrural)].x();
  }
  SagittalPose sagittal;
  FootPose feet[2];
  std::string failure, rom_failure;
  double time = 0.0;
  int frame_index = 0;
  // steps 3 .. n repeat step 2 mirrored (phases 3k .. 3k + 2 are step k + 1's P1, P2, P3)
  const bool mirror = detail::IsMirrorSymmetric(skeleton);
  const int step_frames = phases.size() > 5 ? phases[3].frames + phases[4].frames + phases[5].frames : 0;
  for (std::size_t pi = 0; pi < phases.size(); ++pi) {
    const Phase& ph = phases[pi];
    const int phase_id = int(std::find(record.phases.begin(), record.phases.end(), ph.name) - record.phases.begin());
    const int swing_side = 1 - ph.stance;
    if (mirror && pi >= 6 && pi + 2 < phases.size()) {
      for (int i = 1; i <= ph.frames; ++i) {
        // (both references taken after the new frame is in place: safe if the vector grows)
        const std::size_t source = clip.frames.size() - step_frames;
        clip.frames.emplace_back();
        detail::MirrorFrame(clip.frames[source], S, step_frames / fps, &clip.frames.back());
      }
      frame_index += ph.frames;
      time += ph.frames / fps;
      clip.keyframes.push_back({frame_index, ph.end_keyframe, 0});
      continue;
    }
    double roll_from = 0.0, roll_to = 0.0;  // the rear foot's pitch at K2 and at toe off (P3)
    if (ph.other_mode == 1) {
      TwoLinkSolution unused;
      roll_from = detail::PlantOnPrint(rig, foot, ph.other_ankle, g.HipOn(ph.stance_ankle, ph.angle0), kHeelOffDorsiflexion,
                                       &unused).pitch;
      roll_to = detail::PlantOnPrint(rig, foot, ph.other_ankle, g.HipOn(ph.stance_ankle, ph.angle1), kHeelOffDorsiflexion,
                                     &unused).pitch;
    }
    for (int i = pi == 0 ? 0 : 1; i <= ph.frames; ++i) {
      const double u = double(i) / ph.frames;
      const double angle = ph.angle0 + (ph.angle1 - ph.angle0) * Progress(ph.timing, u);
      const Vec2 hip = g.HipOn(ph.stance_ankle, angle);
      TwoLinkSolution legs[2];
      feet[ph.stance] = g.Stance(ph.stance_ankle, angle, hip, &legs[ph.stance]);
      if (ph.other_mode == 1) {
        // double support: the rear foot rolls over its toes from where the stance rule has it at
        // K2 to where it has it at toe off, its pitch turning steadily in between (the rule itself
        // turns the foot ever faster as the knee comes onto the line from the ball to the hip)
        feet[swing_side] = detail::FootOnBall(foot, ph.other_ankle, roll_from + (roll_to - roll_from) * u);
        legs[swing_side] = SolveTwoLink(hip, feet[swing_side].ankle, rig.thigh, rig.shank, true);
      } else {
        feet[swing_side] = SwingFoot(foot, ph.swing, u);
        KeepSwingAnkle(rig, foot, hip, &feet[swing_side], &legs[swing_side]);
      }
      // the sagittal pose: upright trunk, legs to the feet, arms counter-swinging
      const Vec2 root = hip - rig.root_to_hip;
      sagittal.root_forward = root.x();
      sagittal.root_height = root.y();
      sagittal.pitch.fill(0.0);
      std::uint32_t contacts = 0;
      double leg_line[2] = {0.0, 0.0};
      for (int side = 0; side < 2; ++side) {
        const detail::LegPitches leg = detail::LegFrom(legs[side], feet[side], 0.0);
        if (!leg.reached && failure.empty() && (hip - feet[side].ankle).norm() > rig.thigh + rig.shank + 1e-6) {
          failure = "the " + std::string(kFeet[side]) + " leg cannot reach its foot in " + ph.name + " (step_height " +
                    FormatNumber(p.step_height) + " m, step_length " + FormatNumber(S) + " m)";
        }
        const int h = Index(side == 0 ? Joint::kLHip : Joint::kRHip);
        sagittal.pitch[h] = leg.hip;
        sagittal.pitch[h + 1] = leg.knee;
        sagittal.pitch[h + 2] = leg.ankle;
        sagittal.pitch[h + 3] = leg.toe;
        leg_line[side] = PitchOfDownLink(feet[side].ankle - hip);
        contacts |= detail::SiteContacts(side, feet[side]);
        if (failure.empty() && detail::ToeTipOf(foot, feet[side]).y() < -1e-6) {
          failure = "the " + std::string(kFeet[side]) + " toes go below the floor in " + ph.name +
                    " (step_height " + FormatNumber(p.step_height) + " m, step_length " + FormatNumber(S) +
                    " m): a higher step_height or a shorter step_length lets them clear it";
        }
      }
      for (int side = 0; side < 2; ++side) {
        const int s = Index(side == 0 ? Joint::kLShoulder : Joint::kRShoulder);
        // the arm swings against its own side's leg (a leg forward has the smaller pitch)
        const double arm = arm_gain * std::clamp((leg_line[1 - side] - leg_line[side]) * arm_norm, -1.0, 1.0) / arm_norm;
        sagittal.pitch[s] = arm;
        sagittal.pitch[s + 1] = std::min(0.0, 0.5 * arm);  // the elbow bends as the arm comes forward
      }
      ClipFrame& frame = clip.frames.emplace_back();
      if (!details) {
        frame.com = SagittalForwardKinematics(skeleton, sagittal, 0.0, 0.0, &frame.pose, &frame.model);
      } else {
        // beyond the paper: the pelvis turns toward the swing leg, lists (the swing side drops)
        // and sways over the stance foot; the legs reach the same feet in 3D, the trunk stays
        // upright and facing ahead. All ease in during the start step and out at the end.
        const double weight = ph.name == "start" ? Ease(Easing::kEaseInOut, u)
                              : ph.name == "stop" ? 1.0 - Ease(Easing::kEaseInOut, u)
                              : ph.name == "close" ? 0.0 : 1.0;
        const double over = (hip.x() - g.HeelPrint(ph.stance_ankle).x()) / S;  // 0: hip over the stance heel
        const double stance_profile = (ph.stance == 0 ? 1.0 : -1.0) * std::cos(kPi * std::clamp(over, -0.5, 0.5));
        // +1 at a left heel strike (no further: the legs open a little wider while the rear foot rolls)
        const double legs_apart = std::clamp((leg_line[1] - leg_line[0]) * arm_norm, -1.0, 1.0);
        const double yaw = -weight * DegreesToRadians(p.pelvic_rotation) * legs_apart;
        const double roll = weight * DegreesToRadians(p.pelvic_list) * stance_profile;
        const double sway = weight * p.lateral_sway * stance_profile;
        const Quat pelvis = YawRotation(yaw) * Quat(Eigen::AngleAxisd(roll, Vec3::UnitZ()));
        const Vec3 to_hips(0.0, hip_offset.y(), hip_offset.z());
        const Vec3 hips(sway, hip.y(), hip.x());
        Pose& pose = frame.pose;
        pose = Pose();
        pose.root_translation = hips - pelvis * to_hips;
        pose.rotations[Index(Joint::kHumanoidRoot)] = pelvis;
        // and lower it further where a hip moved away from its foot beyond the leg's reach
        Vec3 ankles[2];
        double drop = 0.0;
        const double reach = rig.thigh + rig.shank;
        for (int side = 0; side < 2; ++side) {
          ankles[side] = Vec3(ankle_x[side], feet[side].ankle.y(), feet[side].ankle.x());
          const Vec3 d = pose.root_translation + pelvis * RestOffsetFromRoot(skeleton, Index(side == 0 ? Joint::kLHip : Joint::kRHip)) - ankles[side];
          const double flat = d.x() * d.x() + d.z() * d.z();
          if (flat < reach * reach) drop = std::max(drop, d.y() - std::sqrt(reach * reach - flat) + 1e-12);
        }
        pose.root_translation.y() -= drop;
        for (int side = 0; side < 2; ++side) {
          const Side leg_side = side == 0 ? Side::kLeft : Side::kRight;
          const Vec3 hip_world = pose.root_translation + pelvis * RestOffsetFromRoot(skeleton, Index(HipJoint(leg_side)));
          LegIkResult leg = SolveLegIk(skeleton, leg_side, pelvis, hip_world, ankles[side], PitchRotation(feet[side].pitch));
          // a swinging foot whose ankle the lowered, turned pelvis bends up beyond its range tips
          // down about its heel (planted feet never move)
          if (feet[side].contacts == 0) {
            const Vec3 heel_offset(0.0, foot.heel.y(), foot.heel.x());
            for (int iteration = 0; iteration < 4; ++iteration) {
              const double excess = AnatomicalAngleDegrees(AnkleJoint(leg_side), leg.ankle) - 19.5;
              if (excess <= 0.0) break;
              const Vec3 heel = ankles[side] + PitchRotation(feet[side].pitch) * heel_offset;
              const double turn = DegreesToRadians(excess);
              feet[side].pitch += turn;
              feet[side].toe_pitch += turn;
              ankles[side] = heel - PitchRotation(feet[side].pitch) * heel_offset;
              leg = SolveLegIk(skeleton, leg_side, pelvis, hip_world, ankles[side], PitchRotation(feet[side].pitch));
            }
          }
          if (!leg.reached && failure.empty()) {
            failure = "with pelvic_rotation " + FormatNumber(p.pelvic_rotation) + " deg, pelvic_list " +
                      FormatNumber(p.pelvic_list) + " deg and lateral_sway " + FormatNumber(p.lateral_sway) + " m the " +
                      std::string(kFeet[side]) + " leg cannot reach its foot in " + ph.name + "; lower them";
          }
          const int h = Index(HipJoint(leg_side));
          pose.rotations[h] = leg.hip;
          pose.rotations[h + 1] = leg.knee;
          pose.rotations[h + 2] = leg.ankle;
          pose.rotations[h + 3] = PitchRotation(feet[side].toe_pitch - feet[side].pitch);
          const int a = Index(side == 0 ? Joint::kLShoulder : Joint::kRShoulder);
          pose.rotations[a] = PitchRotation(sagittal.pitch[a]);
          pose.rotations[a + 1] = PitchRotation(sagittal.pitch[a + 1]);
        }
        pose.rotations[Index(Joint::kVl5)] = pelvis.conjugate();
        ForwardKinematics(skeleton, pose, &frame.model);
        frame.com = CenterOfMass(skeleton, frame.model);
      }
      frame.time = time + u * ph.frames / fps;
      frame.contacts = contacts;
      frame.phase = phase_id;
      frame.motion = 0;
      // range of motion, at every frame computed (the mirrored steps repeat them)
      if (rom_failure.empty()) {
        auto violation = details ? detail::RomViolationOf(frame.pose) : detail::RomViolationOf(sagittal);
        if (violation) rom_failure = "frame " + std::to_string(clip.frames.size() - 1) + " (" + ph.name + ") needs " + *violation;
      }
    }
    frame_index += ph.frames;
    time += ph.frames / fps;
    clip.keyframes.push_back({frame_index, ph.end_keyframe, 0});
  }
  if (!failure.empty()) return Infeasible(failure);
  if (!rom_failure.empty()) {
    return Infeasible(rom_failure + " with step_length " + FormatNumber(S) + " m, step_height " + FormatNumber(p.step_height) +
                      " m, forward_angle " + FormatNumber(p.forward_angle) + " deg, backward_angle " +
                      FormatNumber(p.backward_angle) + " deg");
  }
  clip.motions.push_back(std::move(record));
  return clip;
}

}  // namespace

// --- the motion table's walk: both styles -----------------------------------------------------
namespace {

constexpr std::string_view kStyles[] = {"natural", "paper"};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// the paper's parameters first (in WalkParams order), then style and speed; "auto" = NaN
constexpr ParamSpec kWalkSpecs[] = {
    {"steps", ParamKind::kInteger, "", 4, 1, 200, "steps forward (heel strikes); a closing step then brings the feet together"},
    {"step_length", ParamKind::kNumber, "m", kNaN, 0.05, 1.5,
     "heel print to the other foot's heel print, the walk's mean (it ends steps x step_length ahead); auto: natural from "
     "stature and speed (0.415 x stature at the comfortable speed), paper 0.65"},
    {"step_height", ParamKind::kNumber, "m", kNaN, 0.005, 0.5,
     "natural: least toe clearance in mid-swing (auto 1.6 cm for a 0.9 m leg); paper: swing heel above standing at K1 (auto 0.08)"},
    {"forward_angle", ParamKind::kNumber, "deg", kNaN, 0.0, 45.0, "paper only: stance leg ahead of the vertical at K1 (auto 8)"},
    {"backward_angle", ParamKind::kNumber, "deg", kNaN, 0.0, 45.0, "paper only: front leg behind the vertical at K3 (auto 12)"},
    {"cadence", ParamKind::kNumber, "steps/min", kNaN, 20.0, 200.0,
     "steps per minute; auto: natural speed / step length, paper 110"},
    {"double_support", ParamKind::kNumber, "", kNaN, 0.05, 0.6,
     "paper only: fraction of each step's time with both feet down (auto 0.2; natural: from the speed)"},
    {"lead", ParamKind::kChoice, "", 0.0, 0.0, 1.0, "the foot that steps first", kFeet},
    {"arm_swing", ParamKind::kNumber, "deg", kNaN, 0.0, 45.0,
     "counter-swing of the arms, amplitude at the shoulder; auto: natural 15 (grows with speed), paper 0"},
    {"pelvic_rotation", ParamKind::kNumber, "deg", kNaN, 0.0, 15.0,
     "pelvis yaw toward the swing leg, amplitude; auto: natural 4.5, paper 0"},
    {"pelvic_list", ParamKind::kNumber, "deg", kNaN, 0.0, 10.0,
     "pelvis roll, the swing side dropping, amplitude; auto: natural 3.5, paper 0"},
    {"lateral_sway", ParamKind::kNumber, "m", kNaN, 0.0, 0.08,
     "pelvis sideways toward the stance foot, amplitude; auto: natural so that the ZMP sits over the stance foot, paper 0"},
    {"style", ParamKind::kChoice, "", 1.0, 0.0, 1.0,
     "natural: human gait (heel rocker, knee flexion in loading response, push-off, secondary motion); paper: the "
     "paper's compass gait, exactly", kStyles},
    {"speed", ParamKind::kNumber, "m/s", kNaN, 0.3, 2.5,
     "natural only: walking speed; auto: comfortable speed for the body's leg length (1.36 m/s for a 0.9 m leg)"},
};
constexpr int kStyleIndex = 12, kSpeedIndex = 13;

}  // namespace

std::span<const ParamSpec> WalkSpecs() { return kWalkSpecs; }

Expected<Clip> GenerateNaturalWalk(const Skeleton& skeleton, const NaturalWalkParams& p, const GenerateOptions& options) {
  if (p.steps < 1 || p.steps > 200) {
    return MakeError(ErrorCode::kOutOfRange, "walk: steps = " + std::to_string(p.steps) + " is outside [1, 200]");
  }
  if (Status limbs = detail::CheckSymmetricLimbs(skeleton, "walk"); !limbs) return limbs.error();
  detail::NaturalWalkInput in;
  in.steps = p.steps;
  in.lead = p.lead;
  in.speed = p.speed;
  in.cadence = p.cadence;
  in.step_length = p.step_length;
  in.step_height = p.step_height;
  in.arm_swing = p.arm_swing;
  in.pelvic_rotation = p.pelvic_rotation;
  in.pelvic_list = p.pelvic_list;
  in.lateral_sway = p.lateral_sway;
  auto plan = detail::PlanNaturalWalk(skeleton, in);
  if (!plan) return plan.error();
  std::vector<double> values(std::size(kWalkSpecs), kNaN);
  values[0] = plan->steps;
  values[1] = plan->step_length;
  values[2] = plan->step_height;
  values[5] = plan->cadence;
  values[7] = plan->lead;
  values[8] = plan->arm_swing;
  values[9] = plan->pelvic_rotation;
  values[10] = plan->pelvic_list;
  values[11] = plan->lateral_sway;
  values[kStyleIndex] = 0.0;
  values[kSpeedIndex] = plan->speed;
  std::vector<RecordedParameter> recorded;
  for (int i : {0, kStyleIndex, kSpeedIndex, 5, 1, 2, 7, 8, 9, 10, 11}) {
    const ParamSpec& spec = kWalkSpecs[i];
    recorded.push_back({std::string(spec.name), values[i], std::string(spec.unit),
                        spec.kind == ParamKind::kChoice ? FormatParamValue(spec, values[i]) : ""});
  }
  return detail::GenerateNaturalWalk(skeleton, *plan, std::move(recorded), options);
}

Expected<Clip> GenerateWalkFromValues(const Skeleton& skeleton, std::span<const double> v, const GenerateOptions& options) {
  const bool paper = v[kStyleIndex] == 1.0;
  // the values given must be inside their ranges (auto ones are NaN)
  for (std::size_t i = 0; i < std::size(kWalkSpecs) && i < v.size(); ++i) {
    if (std::isnan(v[i])) continue;
    const double one[] = {v[i]};
    if (Status s = CheckRanges("walk", std::span<const ParamSpec>(&kWalkSpecs[i], 1), one); !s) return s.error();
  }
  auto refuse = [&](int i, std::string_view style, std::string_view other) {
    return MakeError(ErrorCode::kInvalidArgument, "walk: " + std::string(kWalkSpecs[i].name) + " = " + FormatNumber(v[i]) +
                                                      " applies only to style=" + std::string(other) + ", not to style=" +
                                                      std::string(style) + " (set style=" + std::string(other) +
                                                      " or leave " + std::string(kWalkSpecs[i].name) + " out)");
  };
  if (paper) {
    if (!std::isnan(v[kSpeedIndex])) return refuse(kSpeedIndex, "paper", "natural");
    std::vector<double> values(v.begin(), v.begin() + kStyleIndex);
    for (int i = 0; i < kStyleIndex; ++i) {
      if (std::isnan(values[i])) values[i] = kSpecs[i].default_value;
    }
    auto clip = GenerateWalk(skeleton, WalkParams::FromValues(values), options);
    if (clip && !clip->motions.empty()) {
      clip->motions.front().parameters.push_back({"style", 1.0, "", "paper"});
    }
    return clip;
  }
  for (int i : {3, 4, 6}) {
    if (!std::isnan(v[i])) return refuse(i, "natural", "paper");
  }
  NaturalWalkParams p;
  p.steps = int(v[0]);
  p.step_length = v[1];
  p.step_height = v[2];
  p.cadence = v[5];
  p.lead = int(v[7]);
  p.arm_swing = v[8];
  p.pelvic_rotation = v[9];
  p.pelvic_list = v[10];
  p.lateral_sway = v[11];
  p.speed = v[kSpeedIndex];
  return GenerateNaturalWalk(skeleton, p, options);
}

}  // namespace imhap
