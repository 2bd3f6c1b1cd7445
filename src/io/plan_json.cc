#include "imhap/io/plan_json.h"

#include <cmath>

#include "json_util.h"

namespace imhap {

using detail::Json;
using detail::Round9;

namespace {

Json GroundJson(const Vec2& p) { return Json::array({Round9(p.x()), Round9(p.y())}); }
Json Degrees(double radians) { return Round9(RadiansToDegrees(std::remainder(radians, 2.0 * kPi))); }
Json Length(double metres) { return std::isfinite(metres) ? Json(Round9(metres)) : Json(nullptr); }

}  // namespace

std::string PlanToJson(const Plan& plan, const std::string& scene_source) {
  Json j;
  j["format"] = "imhap-plan";
  j["version"] = 1;
  j["scene"] = scene_source;
  j["body"] = plan.clip.skeleton.name;
  j["fps"] = plan.clip.fps;
  j["frame_count"] = plan.clip.frames.size();
  j["duration_s"] = Round9(plan.clip.duration());
  j["path_method"] = plan.path_method;
  j["route_choice"] = plan.route_choice;
  Json path = Json::array();
  for (const Vec2& p : plan.path) path.push_back(GroundJson(p));
  j["path"] = path;
  j["path_length_m"] = Round9(plan.path_length);
  j["half_width_m"] = Round9(plan.half_width);
  j["clearance_radius_m"] = Round9(plan.clearance_radius);
  j["goal"] = GroundJson(plan.goal);
  j["goal_error_m"] = Round9(plan.goal_error);
  // the stretches of the path and the clearance that chose their motion
  Json stretches = Json::array();
  for (const PlanStretch& s : plan.stretches) {
    Json js;
    js["motion"] = s.crouched ? "crouch-walk" : "walk";
    js["from"] = GroundJson(s.from);
    js["to"] = GroundJson(s.to);
    js["length_m"] = Round9((s.to - s.from).norm());
    js["clearance_m"] = Length(s.clearance);
    js["under"] = s.under;
    if (s.crouched) js["hip_height_m"] = Round9(s.hip_height);
    js["reason"] = s.reason;
    stretches.push_back(js);
  }
  j["stretches"] = stretches;
  // the motions in order
  Json motions = Json::array();
  const double fps = plan.clip.fps;
  for (std::size_t i = 0; i < plan.motions.size(); ++i) {
    const PlannedMotion& m = plan.motions[i];
    Json jm;
    jm["index"] = i;
    jm["motion"] = m.motion;
    jm["first_frame"] = m.first_frame;
    jm["last_frame"] = m.last_frame;
    jm["start_time_s"] = Round9(m.first_frame / fps);
    jm["end_time_s"] = Round9(m.last_frame / fps);
    jm["start_position"] = GroundJson(m.start_position);
    jm["end_position"] = GroundJson(m.end_position);
    jm["start_heading_deg"] = Degrees(m.start_heading);
    jm["end_heading_deg"] = Degrees(m.end_heading);
    detail::WriteParameters(&jm, m.parameters, Json::object());
    jm["reason"] = m.reason;
    motions.push_back(jm);
  }
  j["motions"] = motions;
  const CollisionReport& c = plan.collisions;
  j["collisions"] = Json{{"min_distance_m", Length(c.min_distance)},
                         {"frame", c.frame},
                         {"segment", c.segment},
                         {"object", c.object},
                         {"margin_m", Round9(plan.margin)},
                         {"frames_below_margin", c.frames_below_margin},
                         {"first_frame_below_margin", c.first_frame_below_margin}};
  j["notes"] = plan.notes;
  return j.dump(2) + "\n";
}

}  // namespace imhap
