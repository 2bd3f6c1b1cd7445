#include "imhap/view/norms.h"

#include <algorithm>
#include <cmath>

#include "../io/json_util.h"
#include "imhap/core/format.h"
#include "imhap/io/atomic_file.h"

namespace imhap {
namespace {

using detail::FieldError;
using detail::GetNumber;
using detail::Json;
using detail::Member;

constexpr std::size_t kMaxNormsBytes = 4u << 20;
constexpr std::size_t kMaxSamples = 10001;
constexpr std::size_t kMaxCurves = 32;

Expected<std::string> GetString(const Json& j, const char* key, const std::string& source, bool required,
                                const std::string& prefix = "") {
  const Json* v = Member(j, key);
  if (!v) {
    if (required) return FieldError(source, prefix + key, "missing");
    return std::string();
  }
  if (!v->is_string()) return FieldError(source, prefix + key, "expected a string, found " + std::string(v->type_name()));
  return v->get<std::string>();
}

Expected<std::vector<double>> GetNumbers(const Json& j, const std::string& source, const std::string& path) {
  if (!j.is_array()) return FieldError(source, path, "expected an array of numbers, found " + std::string(j.type_name()));
  if (j.empty() || j.size() > kMaxSamples) {
    return FieldError(source, path, std::to_string(j.size()) + " values: expected 1 to " + std::to_string(kMaxSamples));
  }
  std::vector<double> out;
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    auto v = GetNumber(j[i], source, path + "[" + std::to_string(i) + "]");
    if (!v) return v.error();
    out.push_back(*v);
  }
  return out;
}

// a 2-D point of a frame in its sagittal plane: (forward, up)
struct Sagittal {
  Vec3 forward;
  Vec2 operator()(const Vec3& p) const { return Vec2(p.dot(forward), p.y()); }
};

Vec3 ForwardOfHips(const ClipFrame& f) {
  const Vec3 lateral = f.model.joint_positions[Index(Joint::kLHip)] - f.model.joint_positions[Index(Joint::kRHip)];
  const Vec3 forward(-lateral.z(), 0.0, lateral.x());
  return forward.norm() < 1e-9 ? Vec3::UnitZ() : Vec3(forward.normalized());
}

// angle (deg) of the line p -> q from straight down, forward positive
double FromDown(const Vec2& p, const Vec2& q) { return RadiansToDegrees(std::atan2(q.x() - p.x(), -(q.y() - p.y()))); }

}  // namespace

Expected<Norms> NormsFromJson(std::string_view text, const std::string& source) {
  auto parsed = detail::ParseJson(text, source);
  if (!parsed) return parsed.error();
  const Json& j = *parsed;
  if (!j.is_object()) return FieldError(source, "(top level)", "expected an object");
  const Json* format = Member(j, "format");
  if (!format || *format != "imhap-norms") {
    return FieldError(source, "format", "expected \"imhap-norms\" (is this a norms file? docs/render.md)");
  }
  if (const Json* version = Member(j, "version"); version && *version != 1) {
    return FieldError(source, "version", version->dump() + ": this imhap reads version 1");
  }
  Norms n;
  auto name = GetString(j, "name", source, false);
  if (!name) return name.error();
  n.name = *name;
  auto citation = GetString(j, "citation", source, true);
  if (!citation) return citation.error();
  n.citation = *citation;
  auto band = GetString(j, "band", source, false);
  if (!band) return band.error();
  n.band = *band;
  auto cycle = GetString(j, "cycle", source, false);
  if (!cycle) return cycle.error();
  if (cycle->empty() || *cycle == "gait") {
    n.cycle = NormCycle::kGait;
  } else if (*cycle == "motion") {
    n.cycle = NormCycle::kMotion;
  } else {
    return FieldError(source, "cycle", "'" + *cycle + "': expected \"gait\" (heel strike to heel strike) or \"motion\"");
  }
  const Json* percent = Member(j, "percent");
  if (!percent) return FieldError(source, "percent", "missing");
  auto p = GetNumbers(*percent, source, "percent");
  if (!p) return p.error();
  if (p->size() < 2) return FieldError(source, "percent", "needs at least 2 values");
  for (std::size_t i = 0; i < p->size(); ++i) {
    const double v = (*p)[i];
    if (v < 0.0 || v > 100.0 || (i > 0 && !(v > (*p)[i - 1]))) {
      return FieldError(source, "percent[" + std::to_string(i) + "]",
                        FormatNumber(v) + ": expected increasing values in [0, 100]");
    }
  }
  n.percent = std::move(*p);
  if (const Json* events = Member(j, "events"); events && events->is_object()) {
    if (const Json* to = Member(*events, "toe_off_percent")) {
      auto v = GetNumber(*to, source, "events.toe_off_percent");
      if (!v) return v.error();
      if (*v < 0.0 || *v > 100.0) return FieldError(source, "events.toe_off_percent", FormatNumber(*v) + ": expected [0, 100]");
      n.toe_off_percent = *v;
    }
  }
  const Json* curves = Member(j, "curves");
  if (!curves || !curves->is_array() || curves->empty() || curves->size() > kMaxCurves) {
    return FieldError(source, "curves", "expected an array of 1 to " + std::to_string(kMaxCurves) + " curves");
  }
  for (std::size_t c = 0; c < curves->size(); ++c) {
    const Json& jc = (*curves)[c];
    const std::string path = "curves[" + std::to_string(c) + "]";
    if (!jc.is_object()) return FieldError(source, path, "expected an object");
    NormCurve curve;
    const Json* quantity = Member(jc, "quantity");
    if (!quantity || !quantity->is_string()) return FieldError(source, path + ".quantity", "missing or not a string");
    bool known = false;
    std::string names;
    for (std::size_t q = 0; q < std::size(kGaitQuantityNames); ++q) {
      names += (q ? ", " : "") + std::string(kGaitQuantityNames[q]);
      if (kGaitQuantityNames[q] == quantity->get<std::string>()) {
        curve.quantity = GaitQuantity(q);
        known = true;
      }
    }
    if (!known) {
      return FieldError(source, path + ".quantity", "unknown quantity '" + quantity->get<std::string>() + "' (known: " + names + ")");
    }
    auto label = GetString(jc, "label", source, false, path + ".");
    if (!label) return label.error();
    curve.label = label->empty() ? std::string(kGaitQuantityNames[std::size_t(curve.quantity)]) : *label;
    if (const Json* side = Member(jc, "side")) {
      if (*side == "left") {
        curve.side = 0;
      } else if (*side == "right") {
        curve.side = 1;
      } else {
        return FieldError(source, path + ".side", side->dump() + ": expected \"left\" or \"right\"");
      }
    }
    if (const Json* unit = Member(jc, "unit"); unit && *unit != "deg") {
      return FieldError(source, path + ".unit", unit->dump() + ": expected \"deg\"");
    }
    for (auto [key, target] : {std::pair{"mean", &curve.mean}, std::pair{"sd", &curve.sd}}) {
      const Json* v = Member(jc, key);
      if (!v) return FieldError(source, path + "." + key, "missing");
      auto values = GetNumbers(*v, source, path + "." + key);
      if (!values) return values.error();
      if (values->size() != n.percent.size()) {
        return FieldError(source, path + "." + key, std::to_string(values->size()) + " values for " +
                                                        std::to_string(n.percent.size()) + " percent points");
      }
      *target = std::move(*values);
    }
    for (std::size_t i = 0; i < curve.sd.size(); ++i) {
      if (curve.sd[i] < 0.0) {
        return FieldError(source, path + ".sd[" + std::to_string(i) + "]", FormatNumber(curve.sd[i]) + " is negative");
      }
    }
    n.curves.push_back(std::move(curve));
  }
  return n;
}

Expected<Norms> LoadNormsFile(const std::string& path) {
  auto text = ReadFile(path);
  if (!text) return text.error();
  if (text->size() > kMaxNormsBytes) {
    return MakeError(ErrorCode::kLimit, path + ": " + std::to_string(text->size()) + " bytes, over the " +
                                            std::to_string(kMaxNormsBytes) + " bytes a norms file may have");
  }
  return NormsFromJson(*text, path);
}

double GaitAngleDegrees(const ClipFrame& frame, GaitQuantity quantity, int side) {
  const Sagittal s{ForwardOfHips(frame)};
  const bool left = side == 0;
  const auto& j = frame.model.joint_positions;
  const Vec2 hip = s(j[Index(left ? Joint::kLHip : Joint::kRHip)]);
  const Vec2 knee = s(j[Index(left ? Joint::kLKnee : Joint::kRKnee)]);
  const Vec2 ankle = s(j[Index(left ? Joint::kLTalocrural : Joint::kRTalocrural)]);
  const Vec2 ball = s(j[Index(left ? Joint::kLMetatarsophalangeal : Joint::kRMetatarsophalangeal)]);
  const Vec2 heel = s(frame.model.site_positions[Index(left ? Site::kLHeel : Site::kRHeel)]);
  const Vec2 vl5 = s(j[Index(Joint::kVl5)]), skullbase = s(j[Index(Joint::kSkullbase)]);
  const double thigh = FromDown(hip, knee), shank = FromDown(knee, ankle);
  const double trunk = RadiansToDegrees(std::atan2(skullbase.x() - vl5.x(), skullbase.y() - vl5.y()));
  switch (quantity) {
    case GaitQuantity::kKneeFlexion: return thigh - shank;
    case GaitQuantity::kAnkleDorsiflexion:
      return RadiansToDegrees(std::atan2(ball.y() - heel.y(), ball.x() - heel.x())) - shank;
    case GaitQuantity::kThighFlexion: return thigh;
    case GaitQuantity::kHipFlexion: return thigh + trunk;
    case GaitQuantity::kTrunkLean: return trunk;
  }
  return 0.0;
}

std::vector<GaitCycle> GaitCycles(const Clip& clip, int side) {
  const Site heel = side == 0 ? Site::kLHeel : Site::kRHeel;
  const Site toe = side == 0 ? Site::kLToeTip : Site::kRToeTip;
  std::vector<int> strikes;
  for (std::size_t f = 1; f < clip.frames.size(); ++f) {
    if (HasContact(clip.frames[f], heel) && !HasContact(clip.frames[f - 1], heel)) strikes.push_back(int(f));
  }
  std::vector<GaitCycle> cycles;
  for (std::size_t i = 0; i + 1 < strikes.size(); ++i) {
    GaitCycle c{strikes[i], strikes[i + 1], -1};
    for (int f = c.first_frame; f <= c.last_frame; ++f) {
      if (!HasContact(clip.frames[std::size_t(f)], heel) && !HasContact(clip.frames[std::size_t(f)], toe)) {
        c.toe_off_frame = f;
        break;
      }
    }
    cycles.push_back(c);
  }
  return cycles;
}

std::vector<GaitCycle> NormStretches(const Clip& clip, NormCycle cycle, int side) {
  const int n = int(clip.frames.size());
  std::vector<GaitCycle> out;
  if (n == 0) return out;
  if (cycle == NormCycle::kMotion) {
    for (const MotionRecord& m : clip.motions) {
      const int a = std::max(0, m.first_frame), b = std::min(n - 1, m.last_frame);
      if (a < b) out.push_back(GaitCycle{a, b, -1});
    }
  } else {
    out = GaitCycles(clip, side);
  }
  if (out.empty()) out.push_back(GaitCycle{0, n - 1, -1});
  return out;
}

std::vector<double> CycleCurve(const Clip& clip, const GaitCycle& cycle, GaitQuantity quantity, int side,
                               const std::vector<double>& percent) {
  std::vector<double> out;
  const int n = int(clip.frames.size());
  if (n == 0 || cycle.first_frame < 0 || cycle.last_frame >= n || cycle.first_frame > cycle.last_frame) return out;
  const double t0 = clip.frames[std::size_t(cycle.first_frame)].time, t1 = clip.frames[std::size_t(cycle.last_frame)].time;
  out.reserve(percent.size());
  int f = cycle.first_frame;
  for (double p : percent) {
    const double t = t0 + (t1 - t0) * p / 100.0;
    while (f + 1 < cycle.last_frame && clip.frames[std::size_t(f + 1)].time <= t) ++f;
    const int g = std::min(f + 1, cycle.last_frame);
    const double ta = clip.frames[std::size_t(f)].time, tb = clip.frames[std::size_t(g)].time;
    const double w = tb > ta ? std::clamp((t - ta) / (tb - ta), 0.0, 1.0) : 0.0;
    const double a = GaitAngleDegrees(clip.frames[std::size_t(f)], quantity, side);
    const double b = GaitAngleDegrees(clip.frames[std::size_t(g)], quantity, side);
    out.push_back(a + (b - a) * w);
  }
  return out;
}

double RmsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum / double(n));
}

}  // namespace imhap
