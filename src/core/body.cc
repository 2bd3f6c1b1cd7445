#include "imhap/core/body.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "imhap/core/format.h"

namespace imhap {
namespace {

// landmark heights and lengths as fractions of stature H: Winter 2009 / Drillis & Contini
// (BIOMECH.md §2b) for the vertical chain; H-Anim LOA 1 default centres (§1) for widths and for
// the points Winter does not give (root, vl5, skullbase)
constexpr double kAnkleHeight = 0.039;
constexpr double kKneeHeight = 0.285;
constexpr double kHipHeight = 0.530;
constexpr double kRootHeight = 0.824 / 1.7504;      // H-Anim humanoid_root
constexpr double kVl5Height = 1.0568 / 1.7504;      // H-Anim vl5
constexpr double kSkullbaseHeight = 1.6209 / 1.7504;
constexpr double kShoulderHeight = 0.818;
constexpr double kHipHalfWidth = 0.0961 / 1.7504;   // H-Anim l_hip x
constexpr double kShoulderHalfWidth = 0.2029 / 1.7504;
constexpr double kUpperArm = 0.186, kForearm = 0.146, kHand = 0.108;
constexpr double kFootLength = 0.152, kFootBreadth = 0.055;
// along the foot (fractions of foot length): heel behind the ankle from the H-Anim heel and
// ankle sites; the ball (metatarsophalangeal joint) at 73 % of the foot from the heel
constexpr double kHeelBehindAnkle = 0.165;
constexpr double kBallAheadOfAnkle = 0.565;
// hip joint centre above the sitting bones: H-Anim hip minus crotch height
constexpr double kIschialHeight = (0.9124 - 0.8266) / 1.7504;
// head CoM (de Leva: 59.76 % of vertex->gonion, 0.1168 H) and trunk CoM (Dempster thorax and
// abdomen, T12-L1 assumed at 0.70 H, C7-T1 at H-Anim vc7 0.8645 H) as heights over H
constexpr double kHeadComHeight = 1.0 - 0.5976 * 0.1168;
constexpr double kC7Height = 1.5132 / 1.7504;
constexpr double kT12Height = 0.70;

// segment mass fractions of body mass and CoM fractions from the proximal joint
struct MassTable {
  std::string_view name;
  double head_neck, trunk, upper_arm, forearm, hand, thigh, shank, foot;
  double com_thigh, com_shank, com_upper_arm, com_forearm, com_hand;
};
// Dempster via Winter 2009 Table 4.1 (BIOMECH.md §2a)
constexpr MassTable kDempster = {"Dempster (Winter 2009)", 0.081, 0.497, 0.028, 0.016, 0.006,
                                 0.100, 0.0465, 0.0145, 0.433, 0.433, 0.436, 0.430, 0.506};
// Plagenhoef 1983, female (BIOMECH.md §2a); sums to 1.000
constexpr MassTable kPlagenhoefFemale = {"Plagenhoef 1983 female", 0.0820, 0.4500, 0.0290, 0.0157,
                                         0.0050, 0.1175, 0.0535, 0.0133, 0.428, 0.419, 0.458,
                                         0.430, 0.506};
// Dempster's pelvis share of the trunk (pelvis 0.142 of 0.497)
constexpr double kPelvisShareOfTrunk = 0.142 / 0.497;
// Dempster pelvis CoM: 10.5 % from L4-L5 toward the greater trochanter
constexpr double kPelvisComFromL5 = 0.105;

constexpr BodyPreset kPresets[] = {
    {"adult-male", 1.75, 75.0, kDempster.name, "adult man, 50th percentile"},
    {"adult-female", 1.62, 62.0, kPlagenhoefFemale.name, "adult woman, 50th percentile"},
    {"tall-adult", 1.90, 88.0, kDempster.name, "tall adult"},
    {"short-adult", 1.55, 55.0, kDempster.name, "short adult"},
    {"child", 1.20, 23.0, kDempster.name,
     "child of about 7 years; adult proportions scaled (no child segment tables are in the "
     "reference data)"},
};

const MassTable& TableFor(std::string_view name) {
  return name == kPlagenhoefFemale.name ? kPlagenhoefFemale : kDempster;
}

bool IsFinite(double v) { return std::isfinite(v); }

// "body.<field> = <value> <unit> is outside [lo, hi] <unit>" unless value is finite and in range
Status CheckWholeBody(const char* field, double value, const char* unit, double lo, double hi) {
  if (IsFinite(value) && value >= lo && value <= hi) return Status::Ok();
  return MakeError(ErrorCode::kOutOfRange, std::string("body.") + field + " = " + FormatNumber(value) + " " + unit +
                                               " is outside [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "] " + unit);
}

// radii of gyration about the segment CoM over segment length, Dempster via Winter 2009 Table
// 4.1 (BIOMECH.md §2a), indexed by Joint; 0 marks the torso segments the table has no value for
// (sacrum, pelvis, l5), which SegmentGyrationOf models as cylinders
constexpr std::array<double, kJointCount> kGyrationPerLength = {
    0.0,   0.0,                         // sacrum (massless), pelvis
    0.323, 0.302, 0.475, 0.475,         // l thigh, leg, foot (hindfoot; the toes are massless)
    0.323, 0.302, 0.475, 0.475,         // r
    0.0,   0.495,                       // l5 (thorax + abdomen), head + neck
    0.322, 0.303, 0.297,                // l upper arm, forearm, hand
    0.322, 0.303, 0.297};               // r
// radius of the torso cylinders: half Drillis & Contini's hip width (0.191 H, §2b)
constexpr double kTorsoRadius = 0.5 * 0.191;
// the thorax + abdomen mass spans vl5 (L4-L5) to C7-T1: this fraction of vl5 -> skullbase
constexpr double kTrunkSpanOfL5 = (kC7Height - kVl5Height) / (kSkullbaseHeight - kVl5Height);

Vec3 UnitOr(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > 1e-12 ? Vec3(v / n) : fallback;
}

}  // namespace

SegmentGyration SegmentGyrationOf(const Skeleton& sk, int joint) {
  SegmentGyration g;
  const Joint j = Joint(joint);
  auto offset = [&](Joint child) { return sk.offsets[Index(child)]; };
  auto site = [&](Site s) { return sk.site_offsets[Index(s)]; };
  const Vec3 down = -Vec3::UnitY(), up = Vec3::UnitY();
  switch (j) {
    case Joint::kHumanoidRoot: g.axis = UnitOr(offset(Joint::kVl5), up); break;
    case Joint::kSacroiliac: g.axis = up; break;
    case Joint::kLHip: case Joint::kRHip: g.axis = UnitOr(offset(Joint(joint + 1)), down); break;
    case Joint::kLKnee: case Joint::kRKnee: g.axis = UnitOr(offset(Joint(joint + 1)), down); break;
    case Joint::kLTalocrural: case Joint::kRTalocrural:
      g.axis = UnitOr(offset(Joint(joint + 1)), Vec3::UnitZ());
      break;
    case Joint::kLMetatarsophalangeal: g.axis = UnitOr(site(Site::kLToeTip), Vec3::UnitZ()); break;
    case Joint::kRMetatarsophalangeal: g.axis = UnitOr(site(Site::kRToeTip), Vec3::UnitZ()); break;
    case Joint::kVl5: g.axis = UnitOr(offset(Joint::kSkullbase), up); break;
    case Joint::kSkullbase: g.axis = UnitOr(site(Site::kSkullTip), up); break;
    case Joint::kLShoulder: case Joint::kRShoulder:
    case Joint::kLElbow: case Joint::kRElbow: g.axis = UnitOr(offset(Joint(joint + 1)), down); break;
    case Joint::kLRadiocarpal: g.axis = UnitOr(site(Site::kLHandTip), down); break;
    case Joint::kRRadiocarpal: g.axis = UnitOr(site(Site::kRHandTip), down); break;
  }
  const double ratio = kGyrationPerLength[joint];
  if (ratio > 0.0) {
    // uniform solid cylinder of length L and radius r: k_t² = r²/4 + L²/12, k_a² = r²/2
    const double length = sk.segment_length[joint];
    g.transverse = ratio * length;
    const double r2 = std::max(0.0, 4.0 * g.transverse * g.transverse - length * length / 3.0);
    g.axial = std::sqrt(0.5 * r2);
    return g;
  }
  double span = 0.0;
  if (j == Joint::kSacroiliac) {
    span = std::abs(sk.offsets[Index(Joint::kVl5)].y() - sk.offsets[Index(Joint::kSacroiliac)].y());
  } else if (j == Joint::kVl5) {
    span = kTrunkSpanOfL5 * sk.segment_length[joint];
  } else {
    span = sk.segment_length[joint];
  }
  const double r = kTorsoRadius * sk.stature;
  g.transverse = std::sqrt(r * r / 4.0 + span * span / 12.0);
  g.axial = r / std::sqrt(2.0);
  return g;
}

Eigen::Matrix3d SegmentInertia(const Skeleton& sk, int joint) {
  const SegmentGyration g = SegmentGyrationOf(sk, joint);
  const double m = sk.segment_mass[joint];
  const Eigen::Matrix3d aat = g.axis * g.axis.transpose();
  return m * (g.transverse * g.transverse * (Eigen::Matrix3d::Identity() - aat) + g.axial * g.axial * aat);
}

std::span<const BodyPreset> BodyPresets() { return kPresets; }

Expected<BodyDescription> MakePresetBody(std::string_view preset_name, std::optional<double> stature,
                                         std::optional<double> mass) {
  const BodyPreset* preset = nullptr;
  for (const BodyPreset& p : kPresets) {
    if (p.name == preset_name) preset = &p;
  }
  if (preset == nullptr) {
    std::string names;
    for (const BodyPreset& p : kPresets) names += (names.empty() ? "" : ", ") + std::string(p.name);
    return MakeError(ErrorCode::kNotFound,
                     "unknown body preset '" + std::string(preset_name) + "' (presets: " + names + ")");
  }
  const double h = stature.value_or(preset->stature);
  const double m = mass.value_or(preset->mass);
  if (Status ok = CheckWholeBody("stature", h, "m", kMinStature, kMaxStature); !ok) return ok.error();
  if (Status ok = CheckWholeBody("mass", m, "kg", kMinMass, kMaxMass); !ok) return ok.error();
  const MassTable& t = TableFor(preset->mass_table);

  BodyDescription body;
  body.name = std::string(preset->name);
  body.mass_table = std::string(t.name);
  auto set = [&](Joint j, double length, double mass_fraction, Vec3 com_per_length) {
    body.segments[Index(j)] = SegmentSpec{length, mass_fraction * m, com_per_length};
  };
  auto set_both = [&](Joint left, Joint right, double length, double mass_fraction, Vec3 com) {
    set(left, length, mass_fraction, com);
    set(right, length, mass_fraction, com);
  };

  // trunk chain
  const double sacrum = (kVl5Height - kRootHeight) * h;
  const double l5 = (kSkullbaseHeight - kVl5Height) * h;
  const double pelvis = kHipHalfWidth * h;
  body.sacroiliac_fraction = (kHipHeight - kRootHeight) / (kVl5Height - kRootHeight);
  body.shoulder_fraction = (kShoulderHeight - kVl5Height) / (kSkullbaseHeight - kVl5Height);
  body.shoulder_half_width = kShoulderHalfWidth * h;
  set(Joint::kHumanoidRoot, sacrum, 0.0, Vec3(0, 0.5, 0));
  // pelvis CoM just below L4-L5 (≈ vl5 height), in the sacroiliac frame
  const double pelvis_com_height = (kVl5Height + kPelvisComFromL5 * (kHipHeight - kVl5Height) - kHipHeight) * h;
  set(Joint::kSacroiliac, pelvis, t.trunk * kPelvisShareOfTrunk, Vec3(0, pelvis_com_height / pelvis, 0));
  // thorax + abdomen CoM: thorax 82 % from C7-T1 toward T12-L1, abdomen 44 % from T12-L1 toward L4-L5
  const double thorax_com = kC7Height + 0.82 * (kT12Height - kC7Height);
  const double abdomen_com = kT12Height + 0.44 * (kVl5Height - kT12Height);
  const double trunk_com = (0.216 * thorax_com + 0.139 * abdomen_com) / (0.216 + 0.139);
  set(Joint::kVl5, l5, t.trunk * (1.0 - kPelvisShareOfTrunk),
      Vec3(0, (trunk_com - kVl5Height) / (kSkullbaseHeight - kVl5Height), 0));
  const double skull = (1.0 - kSkullbaseHeight) * h;
  set(Joint::kSkullbase, skull, t.head_neck,
      Vec3(0, (kHeadComHeight - kSkullbaseHeight) / (1.0 - kSkullbaseHeight), 0));

  // legs: vertical chain, foot from foot length
  const double foot = kFootLength * h;
  const Vec3 ball(0, -kAnkleHeight * h, kBallAheadOfAnkle * foot);
  const double hindfoot = ball.norm();
  body.hindfoot_direction = ball / hindfoot;
  body.heel_per_length = Vec3(0, -kAnkleHeight * h, -kHeelBehindAnkle * foot) / hindfoot;
  set_both(Joint::kLHip, Joint::kRHip, (kHipHeight - kKneeHeight) * h, t.thigh, Vec3(0, -t.com_thigh, 0));
  set_both(Joint::kLKnee, Joint::kRKnee, (kKneeHeight - kAnkleHeight) * h, t.shank, Vec3(0, -t.com_shank, 0));
  // Dempster's foot CoM: halfway from the malleolus to the head of metatarsal II
  set_both(Joint::kLTalocrural, Joint::kRTalocrural, hindfoot, t.foot, body.hindfoot_direction * 0.5);
  // the toes' mass is part of Dempster's foot
  const double toes = (1.0 - kHeelBehindAnkle - kBallAheadOfAnkle) * foot;
  set_both(Joint::kLMetatarsophalangeal, Joint::kRMetatarsophalangeal, toes, 0.0, Vec3(0, 0, 0.5));

  // arms
  set_both(Joint::kLShoulder, Joint::kRShoulder, kUpperArm * h, t.upper_arm, Vec3(0, -t.com_upper_arm, 0));
  set_both(Joint::kLElbow, Joint::kRElbow, kForearm * h, t.forearm, Vec3(0, -t.com_forearm, 0));
  set_both(Joint::kLRadiocarpal, Joint::kRRadiocarpal, kHand * h, t.hand, Vec3(0, -t.com_hand, 0));

  body.ischial_height = kIschialHeight * h;
  body.foot_breadth = kFootBreadth * h;
  // the pelvis gets the mass the table does not place elsewhere, so that the total is exact
  double total = 0.0;
  for (const SegmentSpec& s : body.segments) total += s.mass;
  body.segments[Index(Joint::kSacroiliac)].mass += m - total;
  return body;
}

Status ScaleBody(BodyDescription* body, std::optional<double> stature, std::optional<double> mass) {
  auto current = BuildSkeleton(*body);
  if (!current) return current.error();
  if (stature) {
    if (Status ok = CheckWholeBody("stature", *stature, "m", kMinStature, kMaxStature); !ok) return ok;
    const double ratio = *stature / current->stature;
    for (SegmentSpec& s : body->segments) s.length *= ratio;
    body->shoulder_half_width *= ratio;
    body->ischial_height *= ratio;
    body->foot_breadth *= ratio;
  }
  if (mass) {
    if (Status ok = CheckWholeBody("mass", *mass, "kg", kMinMass, kMaxMass); !ok) return ok;
    const double ratio = *mass / current->total_mass;
    for (SegmentSpec& s : body->segments) s.mass *= ratio;
  }
  return Status::Ok();
}

Status SetBodyValue(BodyDescription* body, std::string_view key, double value) {
  const std::size_t dot = key.rfind('.');
  if (dot == std::string_view::npos) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "body." + std::string(key) + ": expected body.<segment>.length or body.<segment>.mass");
  }
  const std::string_view segment = key.substr(0, dot);
  const std::string_view field = key.substr(dot + 1);
  if (field != "length" && field != "mass") {
    return MakeError(ErrorCode::kNotFound, "body." + std::string(key) + ": unknown field '" +
                                               std::string(field) + "' (fields: length, mass)");
  }
  std::array<Joint, 2> targets{};
  int count = 0;
  if (auto j = FindSegment(segment)) {
    targets[count++] = *j;
  } else if (auto l = FindSegment("l_" + std::string(segment))) {
    targets[count++] = *l;
    targets[count++] = *FindSegment("r_" + std::string(segment));
  } else {
    std::string names;
    for (std::string_view n : kSegmentNames) names += (names.empty() ? "" : ", ") + std::string(n);
    return MakeError(ErrorCode::kNotFound, "body." + std::string(key) + ": unknown segment '" +
                                               std::string(segment) + "' (segments: " + names +
                                               "; a name without l_/r_ sets both sides)");
  }
  if (!IsFinite(value)) {
    return MakeError(ErrorCode::kInvalidArgument, "body." + std::string(key) + " must be a finite number");
  }
  if (field == "length" && !(value > 0.0 && value <= 2.0)) {
    return MakeError(ErrorCode::kOutOfRange, "body." + std::string(key) + " = " + FormatNumber(value) +
                                                 " m is outside (0, 2] m");
  }
  if (field == "mass" && !(value >= 0.0 && value <= kMaxMass)) {
    return MakeError(ErrorCode::kOutOfRange, "body." + std::string(key) + " = " + FormatNumber(value) +
                                                 " kg is outside [0, " + FormatNumber(kMaxMass) + "] kg");
  }
  for (int i = 0; i < count; ++i) {
    SegmentSpec& s = body->segments[Index(targets[i])];
    (field == "length" ? s.length : s.mass) = value;
  }
  return Status::Ok();
}

Expected<Skeleton> BuildSkeleton(const BodyDescription& body) {
  double total = 0.0;
  for (int j = 0; j < kJointCount; ++j) {
    const SegmentSpec& s = body.segments[j];
    const std::string name(kSegmentNames[j]);
    if (!IsFinite(s.length) || s.length <= 0.0) {
      return MakeError(ErrorCode::kOutOfRange, "body." + name + ".length = " + FormatNumber(s.length) +
                                                   " m: a segment length must be positive");
    }
    if (!IsFinite(s.mass) || s.mass < 0.0) {
      return MakeError(ErrorCode::kOutOfRange, "body." + name + ".mass = " + FormatNumber(s.mass) +
                                                   " kg: a segment mass cannot be negative");
    }
    if (!s.com_per_length.allFinite()) {
      return MakeError(ErrorCode::kInvalidArgument, "body." + name + ": centre of mass is not finite");
    }
    total += s.mass;
  }
  if (!(total >= kMinMass && total <= kMaxMass)) {
    return MakeError(ErrorCode::kOutOfRange, "body: total mass " + FormatNumber(total) +
                                                 " kg (sum of the segments) is outside [" +
                                                 FormatNumber(kMinMass) + ", " +
                                                 FormatNumber(kMaxMass) + "] kg");
  }
  auto length = [&](Joint j) { return body.segments[Index(j)].length; };

  Skeleton sk;
  sk.name = body.name;
  sk.description = body.description;
  sk.total_mass = total;
  sk.foot_breadth = body.foot_breadth;
  const double sacrum = length(Joint::kHumanoidRoot);
  const double pelvis = length(Joint::kSacroiliac);
  const double l5 = length(Joint::kVl5);
  auto& o = sk.offsets;
  o[Index(Joint::kSacroiliac)] = Vec3(0, body.sacroiliac_fraction * sacrum, 0);
  o[Index(Joint::kVl5)] = Vec3(0, sacrum, 0);
  o[Index(Joint::kSkullbase)] = Vec3(0, l5, 0);
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;  // +X is the character's left
    const Joint hip = side == 0 ? Joint::kLHip : Joint::kRHip;
    const Joint shoulder = side == 0 ? Joint::kLShoulder : Joint::kRShoulder;
    const int h = Index(hip);
    o[h] = Vec3(sign * pelvis, 0, 0);
    o[h + 1] = Vec3(0, -length(hip), 0);                                           // knee
    o[h + 2] = Vec3(0, -length(Joint(h + 1)), 0);                                  // ankle
    o[h + 3] = body.hindfoot_direction * length(Joint(h + 2));                     // ball
    const int s = Index(shoulder);
    o[s] = Vec3(sign * body.shoulder_half_width, body.shoulder_fraction * l5, 0);
    o[s + 1] = Vec3(0, -length(shoulder), 0);                                      // elbow
    o[s + 2] = Vec3(0, -length(Joint(s + 1)), 0);                                  // wrist
    const Site heel = side == 0 ? Site::kLHeel : Site::kRHeel;
    const Site toe = side == 0 ? Site::kLToeTip : Site::kRToeTip;
    const Site hand = side == 0 ? Site::kLHandTip : Site::kRHandTip;
    const Site ischium = side == 0 ? Site::kLIschialTuberosity : Site::kRIschialTuberosity;
    sk.site_offsets[Index(heel)] = body.heel_per_length * length(Joint(h + 2));
    sk.site_offsets[Index(toe)] = Vec3(0, 0, length(Joint(h + 3)));
    sk.site_offsets[Index(hand)] = Vec3(0, -length(Joint(s + 2)), 0);
    sk.site_offsets[Index(ischium)] = Vec3(sign * 0.6 * pelvis, -body.ischial_height, 0);
  }
  sk.site_offsets[Index(Site::kSkullTip)] = Vec3(0, length(Joint::kSkullbase), 0);
  for (int j = 0; j < kJointCount; ++j) {
    sk.segment_mass[j] = body.segments[j].mass;
    sk.segment_length[j] = body.segments[j].length;
    sk.segment_com[j] = body.segments[j].com_per_length * body.segments[j].length;
  }

  // stand the rest pose on the floor: the lowest foot point (heel, ball or toe) at y = 0
  Vec3 sacroiliac_from_root = o[Index(Joint::kSacroiliac)];
  Vec3 ankle_from_root = sacroiliac_from_root + o[Index(Joint::kLHip)] + o[Index(Joint::kLKnee)] +
                         o[Index(Joint::kLTalocrural)];
  double lowest = std::min({sk.site_offsets[Index(Site::kLHeel)].y(),
                            o[Index(Joint::kLMetatarsophalangeal)].y()});
  sk.root_rest_position = Vec3(0, -(ankle_from_root.y() + lowest), 0);
  sk.stature = sk.root_rest_position.y() + o[Index(Joint::kVl5)].y() + l5 + length(Joint::kSkullbase);
  if (!(sk.stature >= kMinStature && sk.stature <= kMaxStature)) {
    return MakeError(ErrorCode::kOutOfRange, "body: the segment lengths give a stature of " +
                                                 FormatNumber(sk.stature) + " m, outside [" +
                                                 FormatNumber(kMinStature) + ", " +
                                                 FormatNumber(kMaxStature) + "] m");
  }
  return sk;
}

}  // namespace imhap
