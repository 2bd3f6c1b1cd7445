#include "imhap/plan/planner.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <queue>

#include "imhap/core/format.h"
#include "imhap/motion/motion.h"
#include "imhap/motion/sequence.h"
#include "imhap/motion/walk.h"
#include "footprint.h"

namespace imhap {
namespace {

using plan::Blocker;
using plan::FootprintIndex;
using plan::kTurnThreshold;
using plan::PathFailure;
using plan::Rect;
using plan::ShortestPath;
using plan::Simplify;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinWalkStep = 0.15;    // m, the shortest walk step tried (at reduced leg angles)
constexpr double kMaxWalkStep = 0.85;    // m
constexpr double kMinCrouchStep = 0.10;  // m
constexpr double kMaxCrouchStep = 0.60;  // m
constexpr double kShortestCrouch = 0.05; // m, crouch-walk's shortest step: shorter stretches squat and rise on the spot
constexpr double kWalkSpeed = 0.65 * 110.0 / 60.0;   // m/s, the default walk (for the adult's 1.75 m)
constexpr double kCrouchSpeed = 0.40 * 90.0 / 60.0;  // m/s, the default crouch-walk
constexpr int kMaxFrames = 200000;      // the most frames a plan may have (about 400 MB)
constexpr int kMaxSteps = 200;           // the most steps walk and crouch-walk take in one motion
constexpr double kMaxExtent = 1e3;       // m, every place and size in a scene is within this
// the planner's work budget (docs/planner.md): obstacles and chairs in a scene, and the path
// searches' segment-rectangle tests and swept grid cells over the whole plan (replans included)
constexpr std::size_t kMaxObstacles = 20000;
constexpr std::uint64_t kMaxSearchWork = 20000000;

// step counts to try for a stretch, nearest the preferred count n0 first: n0, n0 + 1, n0 - 1, ...
std::vector<int> StepCountsNear(int n0) {
  std::vector<int> counts;
  for (int k = 0; k < 8; ++k) {
    const int n = n0 + ((k % 2 == 1) ? (k + 1) / 2 : -(k / 2));
    if (n >= 1) counts.push_back(n);
  }
  return counts;
}

std::string Point(const Vec2& p) { return "[" + FormatFixed(p.x(), 2) + ", " + FormatFixed(p.y(), 2) + "]"; }
std::string Metres(double v) { return FormatFixed(v, 2) + " m"; }
std::string Steps(int n) { return std::to_string(n) + (n == 1 ? " step" : " steps"); }
std::string Degrees(double rad) { return FormatFixed(RadiansToDegrees(rad), 1) + " deg"; }

double WrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

// --- the planner ---------------------------------------------------------------------------------

struct Settings {
  std::vector<ParamSetting> values;
  std::optional<double> Number(const std::string& name) const {
    for (auto it = values.rbegin(); it != values.rend(); ++it) {
      if (it->name == name) {
        char* end = nullptr;
        const double v = std::strtod(it->value.c_str(), &end);
        if (end != it->value.c_str() && *end == '\0') return v;
      }
    }
    return std::nullopt;
  }
  bool Has(const std::string& name) const {
    return std::any_of(values.begin(), values.end(), [&](const ParamSetting& s) { return s.name == name; });
  }
};

// the walk's style as set, else the table's default
bool WalkIsPaper(const Settings& walk) {
  for (auto it = walk.values.rbegin(); it != walk.values.rend(); ++it) {
    if (it->name == "style") return it->value == "paper";
  }
  for (const ParamSpec& spec : WalkSpecs()) {
    if (spec.name == "style") return FormatParamValue(spec, spec.default_value) == "paper";
  }
  return true;
}

// where a crouch needs to be, along one straight stretch
struct Crouch {
  double from = 0.0, to = 0.0;  // m along the stretch: where the squat ends and the rise starts
  double clearance = kInf;      // lowest underside
  std::string under;            // names of the obstacles
  double hip_height = 0.0;
};

struct CrouchSample {
  bool ok = false;
  double top = 0.0;  // highest point of the body's capsules while crouch-walking
};

class Planner {
 public:
  Planner(const Scene& scene, const Skeleton& skeleton)
      : scene_(scene), skeleton_(skeleton), capsules_(MakeCapsuleModel(skeleton)) {}

  Expected<Plan> Run();

 private:
  const Settings& SettingsOf(const std::string& motion);
  Status Validate();
  Expected<double> ChairEdge(const SceneChair& chair, const std::string& motion);
  std::vector<ParamSetting> ChairSettings(const SceneChair& chair, const std::string& motion);
  std::vector<Rect> BlockingRects(bool crouchable_block, double grow, const std::vector<double>& extra);
  Status CheckFree(const Vec2& p, const std::vector<Rect>& rects, const std::string& what);
  Expected<std::vector<Vec2>> Route(const std::vector<Vec2>& points, const std::vector<Rect>& rects, double max_length = kInf);
  plan::PathResult Search(const Vec2& a, const Vec2& b, const FootprintIndex& index, double max_length);
  Error OverBudget(const Vec2& a, const Vec2& b, const FootprintIndex& index) const;
  std::uint64_t search_work_ = 0;  // the path searches' work so far (FootprintIndex::work)
  std::vector<Crouch> CrouchesAlong(const Vec2& a, const Vec2& b);
  double WalkClearance(const Vec2& a, const Vec2& b, std::string* under);
  Expected<double> HipHeightFor(double clearance, const std::string& under);
  std::optional<double> LowestCrouch(double known_bad);
  double TransitionReach(double hip_height, double clearance);
  const CrouchSample& Sample(double hip_height);
  GenerateOptions Trial() const { return GenerateOptions{scene_.fps, false}; }
  // the body's size against the default adult's 1.75 m: the preferred step lengths scale with it
  double Scale() const { return skeleton_.stature / 1.75; }
  double CrouchReach();
  static constexpr int kReplans = 4;  // plans again at most this often after coming too close
  double EstimateTime(const std::vector<Vec2>& path);
  bool UnderLow(const Vec2& p) const;
  Expected<Plan> Generate(const std::vector<Vec2>& path, const SceneChair* start_chair, const SceneChair* goal_chair,
                          const Vec2& first, double first_heading);
  Status AddTurn(SequenceBuilder* builder, double heading, const std::string& why, const Crouch* crouched = nullptr);
  Status AddWalk(SequenceBuilder* builder, double length, const std::string& why);
  Status AddCrouchWalk(SequenceBuilder* builder, double length, const Crouch& crouch);
  std::string CrouchWhy(const Crouch& crouch) const;
  std::vector<ParamSetting> CrouchPosture(double hip_height);
  void CheckParts(const Clip& clip, std::size_t keep);
  // calls f(capsules) with the body's capsules at each frame of `clip`
  template <class F>
  void ForEachPosedFrame(const Clip& clip, F&& f) const {
    std::array<Capsule, kMaxCapsules> buffer;
    const std::span<Capsule> caps(buffer.data(), std::size_t(capsules_.size()));
    for (const ClipFrame& frame : clip.frames) {
      PoseCapsules(capsules_, frame.model, caps);
      f(std::span<const Capsule>(caps));
    }
  }
  // the farthest the capsules reach horizontally from the ground origin, plus the margin, counting
  // only those whose top is at least `from_height`
  double HorizontalReach(std::span<const Capsule> caps, double from_height) const {
    double reach = 0.0;
    for (const Capsule& c : caps) {
      if (std::max(c.a.y(), c.b.y()) + c.radius < from_height) continue;
      for (const Vec3& p : {c.a, c.b}) reach = std::max(reach, Vec2(p.x(), p.z()).norm() + c.radius + scene_.margin);
    }
    return reach;
  }
  Status AddMotion(SequenceBuilder* builder, const std::string& motion, std::vector<ParamSetting> settings,
                   const std::string& why);
  // the top of a standing or walking body (a walking head rises a hair above the stature) plus the
  // margin: overhead obstacles below it must be crouched under
  double StandingNeed() const { return standing_top_ + scene_.margin; }
  // an obstacle's underside as the plan takes it (lowered after a motion came too close to it)
  double Underside(const Obstacle& o) const { return o.underside() - lower_[std::size_t(&o - scene_.obstacles.data())]; }
  bool LowOverhead(const Obstacle& o) const {
    return o.kind == ObstacleKind::kOverhead && Underside(o) < StandingNeed() && o.box.center.y() + 0.5 * o.box.size.y() > 0.0;
  }
  double standing_top_ = 0.0;


  // IMHAP_DEBUG_PLAN: the time each stage took, on stderr
  void Stamp(const char* stage) {
    if (!debug_) return;
    const auto now = std::chrono::steady_clock::now();
    std::fprintf(stderr, "%-24s %8.0f us\n", stage, std::chrono::duration<double, std::micro>(now - stamp_).count());
    stamp_ = now;
  }
  bool debug_ = std::getenv("IMHAP_DEBUG_PLAN") != nullptr;
  std::chrono::steady_clock::time_point stamp_ = std::chrono::steady_clock::now();

  const Scene& scene_;
  const Skeleton& skeleton_;
  CapsuleModel capsules_;
  std::map<std::string, Settings> settings_;
  double half_width_ = 0.0, radius_ = 0.0;
  std::map<long, CrouchSample> samples_;  // by hip height (1e-5 m)
  std::map<long, double> hip_heights_;    // by clearance (1e-5 m)
  double crouch_reach_ = 0.0;
  std::optional<double> lowest_crouch_;  // m, the lowest hip height the crouch works at, once known
  std::map<std::pair<int, int>, double> reaches_;  // (hip cm, clearance cm) -> reach
  std::vector<PlannedMotion> planned_;
  std::size_t checked_ = 0;                        // parts checked for collisions
  CollisionReport collisions_;                     // of those parts
  std::vector<CollisionObject> obstacle_objects_;  // the scene's obstacles as collision objects
  Scene chairs_only_;                              // the scene without its obstacles
  bool objects_ready_ = false;
  std::vector<PlanStretch> stretches_;
  std::vector<std::string> notes_;         // this attempt's
  std::vector<std::string> replan_notes_;  // why each earlier attempt was planned again
  std::vector<double> extra_;  // per obstacle and chair: footprint grown further after a collision
  std::vector<double> lower_;  // per obstacle: its underside taken as this much lower after a crouch came too close
  std::vector<std::string> too_low_;  // per obstacle: why no crouch gets under it, or empty
};

const Settings& Planner::SettingsOf(const std::string& motion) { return settings_[motion]; }

Status Planner::Validate() {
  if (scene_.obstacles.size() + scene_.chairs.size() > kMaxObstacles) {
    return MakeError(ErrorCode::kLimit, scene_.source + ": obstacles: " + std::to_string(scene_.obstacles.size()) +
                                            " obstacles and " + std::to_string(scene_.chairs.size()) +
                                            " chairs are more than the " + std::to_string(kMaxObstacles) +
                                            " the planner takes (its work budget, docs/planner.md)");
  }
  // places and sizes within kMaxExtent (1 km: a longer route is hundreds of megabytes of frames)
  auto within = [&](double v, const std::string& what) -> Status {
    if (std::abs(v) <= kMaxExtent) return {};
    return MakeError(ErrorCode::kOutOfRange, scene_.source + ": " + what + ": " + FormatNumber(v) + " m is outside [" +
                                                 FormatNumber(-kMaxExtent) + ", " + FormatNumber(kMaxExtent) + "] m");
  };
  std::vector<std::pair<double, std::string>> values = {{scene_.start.position.x(), "start.position[0]"},
                                                         {scene_.start.position.y(), "start.position[1]"},
                                                         {scene_.goal.position.x(), "goal.position[0]"},
                                                         {scene_.goal.position.y(), "goal.position[1]"}};
  for (std::size_t i = 0; i < scene_.waypoints.size(); ++i) {
    values.push_back({scene_.waypoints[i].x(), "waypoints[" + std::to_string(i) + "][0]"});
    values.push_back({scene_.waypoints[i].y(), "waypoints[" + std::to_string(i) + "][1]"});
  }
  for (const Obstacle& o : scene_.obstacles) {
    for (int k = 0; k < 3; ++k) {
      values.push_back({o.box.center[k], o.where + ".center[" + std::to_string(k) + "]"});
      values.push_back({o.box.size[k], o.where + ".size[" + std::to_string(k) + "]"});
    }
  }
  for (const SceneChair& c : scene_.chairs) {
    values.push_back({c.position.x(), c.where + ".position[0]"});
    values.push_back({c.position.y(), c.where + ".position[1]"});
  }
  for (const auto& [v, what] : values) {
    if (Status s = within(v, what); !s) return s;
  }
  for (const auto& [motion, values] : scene_.motion_settings) {
    for (const ParamSetting& s : values) {
      const bool crouch = motion == "crouch-walk" || motion == "crouch-turn" || motion == "squat" || motion == "rise";
      const bool planned = ((motion == "walk" || motion == "crouch-walk") && s.name == "steps") || ((motion == "turn" || motion == "crouch-turn") && s.name == "angle") ||
                           (crouch && s.name == "hip_height") ||
                           ((motion == "stand-up" || motion == "sit-down") && s.name == "chair_height") ||
                           ((motion == "walk" || motion == "crouch-walk") && s.name == "lead");
      if (planned) {
        return MakeError(ErrorCode::kInvalidArgument, scene_.source + ": motions." + motion + "." + s.name +
                                                          ": the planner chooses it (from the path, the clearance or the chair)");
      }
    }
    // the values themselves, now rather than at every try
    const MotionInfo* info = FindMotion(motion);
    if (info == nullptr) return MakeError(ErrorCode::kNotFound, scene_.source + ": motions." + motion + ": " + UnknownMotion(motion).message);
    auto resolved = ResolveParams(info->name, info->params, values);
    if (!resolved) return MakeError(resolved.error().code, scene_.source + ": motions." + motion + ": " + resolved.error().message);
    settings_[motion].values.insert(settings_[motion].values.end(), values.begin(), values.end());
  }
  return {};
}

// Every chair-state parameter of stand-up or sit-down (MotionInfo::carried): the scene's setting for
// `motion`, else the default, and the chair's height. Given explicitly, so that a sit-down does not
// take the stand-up's values the sequence would carry over, and ChairEdge solves the same chair.
std::vector<ParamSetting> Planner::ChairSettings(const SceneChair& chair, const std::string& motion) {
  std::vector<ParamSetting> settings;
  const MotionInfo* info = FindMotion(motion);
  for (std::string_view name : info->carried) {
    const std::string key(name);
    if (key == "chair_height") {
      settings.push_back({key, FormatExact(chair.seat_height)});
      continue;
    }
    for (const ParamSpec& spec : info->params) {
      if (spec.name != name) continue;
      const Settings& given = SettingsOf(motion);
      auto it = std::find_if(given.values.rbegin(), given.values.rend(), [&](const ParamSetting& s) { return s.name == key; });
      settings.push_back({key, it != given.values.rend() ? it->value
                                                         : (spec.kind == ParamKind::kNumber || spec.kind == ParamKind::kInteger
                                                                ? FormatExact(spec.default_value)
                                                                : FormatParamValue(spec, spec.default_value))});
    }
  }
  return settings;
}

// the seat's front edge in the stand-up's own frame (z, negative: behind the feet)
Expected<double> Planner::ChairEdge(const SceneChair& chair, const std::string& motion) {
  std::vector<ParamSetting> settings = SettingsOf(motion).values;
  const std::vector<ParamSetting> state = ChairSettings(chair, motion);
  settings.insert(settings.end(), state.begin(), state.end());
  auto clip = GenerateMotion("stand-up", skeleton_, settings, GenerateOptions{scene_.fps});
  if (!clip) {
    // (sit-down is stand-up reversed: it has the same limits)
    std::string message = clip.error().message;
    if (motion != "stand-up" && message.rfind("stand-up:", 0) == 0) message = motion + ":" + message.substr(9);
    return MakeError(clip.error().code, chair.where + ": chair '" + chair.name + "' (seat_height " +
                                            Metres(chair.seat_height) + ") does not suit this body for " + motion +
                                            ": " + message);
  }
  return clip->chairs.front().seat_front.z();
}

std::vector<Rect> Planner::BlockingRects(bool crouchable_block, double grow, const std::vector<double>& extra) {
  std::vector<Rect> rects;
  for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
    const Obstacle& o = scene_.obstacles[i];
    if (o.box.center.y() + 0.5 * o.box.size.y() <= 0.0) continue;  // under the floor
    // overhead obstacles block when no crouch gets under them, or when asked (the way around)
    bool blocks = o.kind == ObstacleKind::kBlocking;
    if (LowOverhead(o) && (crouchable_block || !too_low_[i].empty())) blocks = true;
    if (blocks) rects.push_back(Rect::FromBox(o.box, grow + extra[i], int(i)));
  }
  for (std::size_t c = 0; c < scene_.chairs.size(); ++c) {
    const SceneChair& chair = scene_.chairs[c];
    const int source = int(scene_.obstacles.size() + c);
    rects.push_back(Rect::FromBox(chair.seat_box(), grow + extra[source], source));
    if (chair.back_height > 0.0) rects.push_back(Rect::FromBox(chair.back_box(), grow + extra[source], source));
  }
  return rects;
}

std::string SourceName(const Scene& scene, int source) {
  if (source < int(scene.obstacles.size())) {
    const Obstacle& o = scene.obstacles[source];
    return std::string(o.kind == ObstacleKind::kBlocking ? "obstacle" : "overhead obstacle") + " '" + o.name + "' (" + o.where + ")";
  }
  const SceneChair& c = scene.chairs[source - scene.obstacles.size()];
  return "chair '" + c.name + "' (" + c.where + ")";
}

Status Planner::CheckFree(const Vec2& p, const std::vector<Rect>& rects, const std::string& what) {
  for (const Rect& r : rects) {
    if (!r.Inside(p)) continue;
    const Rect raw = Rect::FromBox(r.source < int(scene_.obstacles.size())
                                       ? scene_.obstacles[r.source].box
                                       : scene_.chairs[r.source - scene_.obstacles.size()].seat_box(),
                                   0.0, r.source);
    const double d = raw.Distance(p);
    return MakeError(ErrorCode::kInfeasible,
                     scene_.source + ": " + what + " " + Point(p) +
                         (d <= 0.0 ? " is inside " + SourceName(scene_, r.source)
                                   : " is " + Metres(d) + " from " + SourceName(scene_, r.source)) +
                         "; the body needs " + Metres(radius_) + " around it (half-width " + Metres(half_width_) +
                         " + margin " + Metres(scene_.margin) + ")");
  }
  return {};
}

// the path through `points` (start, waypoints, goal) around `rects`
Expected<std::vector<Vec2>> Planner::Route(const std::vector<Vec2>& points, const std::vector<Rect>& rects, double max_length) {
  // (the grid and the graph's corners once for every leg)
  const FootprintIndex index(rects, points);
  std::vector<Vec2> path;
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    plan::PathResult found = Search(points[i], points[i + 1], index, max_length - length);
    if (found.failure == PathFailure::kBudget) return OverBudget(points[i], points[i + 1], index);
    const std::optional<std::vector<Vec2>>& leg = found.path;
    if (!leg && max_length < kInf) return MakeError(ErrorCode::kInfeasible, "no route within " + Metres(max_length));
    if (!leg) {
      std::string message = scene_.source + ": no route from " + Point(points[i]) + " to " + Point(points[i + 1]) +
                            " keeps the body's " + Metres(radius_) + " (half-width + margin) from the obstacles";
      // is it an overhang too low for any crouch?
      std::vector<Rect> without_low;
      for (const Rect& r : rects) {
        const bool low = r.source < int(scene_.obstacles.size()) &&
                         scene_.obstacles[r.source].kind == ObstacleKind::kOverhead;
        if (!low) without_low.push_back(r);
      }
      if (without_low.size() < rects.size()) {
        const FootprintIndex without(without_low, points);
        plan::PathResult under = Search(points[i], points[i + 1], without, kInf);
        if (under.failure == PathFailure::kBudget) return OverBudget(points[i], points[i + 1], without);
        if (under.path) {
          for (std::size_t k = 0; k + 1 < under.path->size(); ++k) {
            if (const Rect* low = index.FirstBlocker((*under.path)[k], (*under.path)[k + 1])) {
              message += "; the way passes under " + too_low_[low->source];
              break;
            }
          }
        }
      }
      // what walls the start or the goal in: the footprints met looking out from it
      if (found.failure == PathFailure::kStartEnclosed || found.failure == PathFailure::kGoalEnclosed) {
        // (a search that ran out of nodes on the start's side: the start is the walled-in one
        // unless it can see out)
        int start_sees_out = 0;
        if (found.failure == PathFailure::kStartEnclosed) plan::Surrounding(rects, points[i], 64, &start_sees_out);
        const bool goal = found.failure == PathFailure::kGoalEnclosed || start_sees_out > 0;
        const Vec2& walled = goal ? points[i + 1] : points[i];
        std::vector<int> sources;
        for (int r : plan::Surrounding(rects, walled)) {
          const int source = rects[std::size_t(r)].source;
          if (std::find(sources.begin(), sources.end(), source) == sources.end()) sources.push_back(source);
        }
        message += "; " + Point(walled) + " is walled in: no gap the body fits through leads out of the floor around it";
        if (!sources.empty()) {
          message += "; looking out from it, the way is closed by ";
          constexpr std::size_t kNamed = 6;
          for (std::size_t k = 0; k < std::min(kNamed, sources.size()); ++k) {
            message += (k == 0 ? "" : ", ") + SourceName(scene_, sources[k]);
          }
          if (sources.size() > kNamed) message += " and " + std::to_string(sources.size() - kNamed) + " more";
        }
      }
      return MakeError(ErrorCode::kInfeasible, message);
    }
    for (std::size_t k = 0; k + 1 < leg->size(); ++k) length += ((*leg)[k + 1] - (*leg)[k]).norm();
    path.insert(path.end(), leg->begin() + (path.empty() ? 0 : 1), leg->end());
  }
  return Simplify(path);
}

// a path search within what is left of the plan's work budget
plan::PathResult Planner::Search(const Vec2& a, const Vec2& b, const FootprintIndex& index, double max_length) {
  const std::uint64_t left = search_work_ < kMaxSearchWork ? kMaxSearchWork - search_work_ : 0;
  plan::PathResult found = ShortestPath(a, b, index, max_length, left);
  search_work_ += found.work;
  return found;
}

Error Planner::OverBudget(const Vec2& a, const Vec2& b, const FootprintIndex& index) const {
  return MakeError(ErrorCode::kLimit, scene_.source + ": the route search from " + Point(a) + " to " + Point(b) +
                                          " through " + std::to_string(index.rects().size()) + " footprints (" +
                                          std::to_string(index.corners().size()) +
                                          " corners) went over the planner's work budget of " +
                                          std::to_string(kMaxSearchWork) + " segment tests and swept cells (docs/planner.md)");
}

const CrouchSample& Planner::Sample(double hip_height) {
  const long key = std::lround(hip_height * 1e5);
  auto it = samples_.find(key);
  if (it != samples_.end()) return it->second;
  std::vector<ParamSetting> settings = SettingsOf("crouch-walk").values;
  const std::vector<ParamSetting> posture = CrouchPosture(hip_height);
  settings.insert(settings.end(), posture.begin(), posture.end());
  settings.push_back({"steps", "1"});
  if (!SettingsOf("crouch-walk").Has("step_length")) {
    settings.push_back({"step_length", FormatExact(0.40 * Scale())});
  }
  // (at 30 fps: the top is the crouch's, the hips' bob included, at a fraction of the frames)
  const auto started = std::chrono::steady_clock::now();
  auto clip = GenerateMotion("crouch-walk", skeleton_, settings, GenerateOptions{30.0, false});
  if (debug_) {
    std::fprintf(stderr, "  sample %.4f %s %6.0f us\n", hip_height, clip ? "ok" : "fail",
                 std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - started).count());
  }
  CrouchSample s;
  if (clip) {
    s.ok = true;
    ForEachPosedFrame(*clip, [&](std::span<const Capsule> caps) { s.top = std::max(s.top, CapsulesTop(caps)); });
  }
  return samples_.emplace(key, s).first->second;
}

// how far the body reaches horizontally from its ground point while crouch-walking (the arms held
// forward), plus the margin
double Planner::CrouchReach() {
  if (crouch_reach_ > 0.0) return crouch_reach_;
  std::vector<ParamSetting> settings = SettingsOf("crouch-walk").values;
  settings.push_back({"steps", "1"});
  settings.push_back({"step_length", FormatExact(0.40 * Scale())});
  const std::vector<ParamSetting> posture = CrouchPosture(0.6 * skeleton_.root_rest_position.y());
  settings.insert(settings.end(), posture.begin(), posture.end());
  crouch_reach_ = radius_;
  if (auto clip = GenerateMotion("crouch-walk", skeleton_, settings, Trial())) {
    clip->frames.resize(1);  // (the crouch itself: its first frame)
    ForEachPosedFrame(*clip, [&](std::span<const Capsule> caps) {
      crouch_reach_ = std::max(crouch_reach_, HorizontalReach(caps, -kInf));
    });
  }
  return crouch_reach_;
}

// the lowest hip height at which the crouch works, found once by bisection (nullopt: none works)
std::optional<double> Planner::LowestCrouch(double known_bad) {
  if (lowest_crouch_) return lowest_crouch_;
  const double highest = skeleton_.root_rest_position.y() - 0.03;
  double good = highest;
  while (!Sample(good).ok && good > known_bad + 0.05) good -= 0.05;
  if (!Sample(good).ok) return std::nullopt;
  double bad = known_bad;
  while (good - bad > 0.01) {
    const double mid = 0.5 * (good + bad);
    (Sample(mid).ok ? good : bad) = mid;
  }
  lowest_crouch_ = good;
  return good;
}

// The highest crouch whose top clears `clearance` by the margin (within 1 cm below it). The top
// falls with the hip height a little faster than one for one (the trunk leans more), so the
// search interpolates between the samples that bracket the target, starting from a guess.
Expected<double> Planner::HipHeightFor(double clearance, const std::string& under) {
  const long key = std::lround(clearance * 1e5);
  if (auto it = hip_heights_.find(key); it != hip_heights_.end()) return it->second;
  const double target = clearance - scene_.margin;
  const double highest = skeleton_.root_rest_position.y() - 0.03;
  auto too_low = [&](double lowest) {
    return MakeError(ErrorCode::kInfeasible,
                     under + ": underside at " + Metres(clearance) + " is lower than the lowest crouch needs (" +
                         Metres(Sample(lowest).top + scene_.margin) + ": the body's top at " + Metres(Sample(lowest).top) +
                         " crouch-walking at hip_height " + Metres(lowest) + " + margin " + Metres(scene_.margin) + ")");
  };
  if (lowest_crouch_ && Sample(*lowest_crouch_).top > target) return too_low(*lowest_crouch_);
  // the samples so far that bracket the target: the highest that clears it, the lowest that does not
  double below = -1.0, above = -1.0;
  auto bracket = [&] {
    below = above = -1.0;
    for (const auto& [k, sample] : samples_) {
      const double h = k * 1e-5;
      if (!sample.ok) continue;
      if (sample.top <= target && h > below) below = h;
      if (sample.top > target && (above < 0.0 || h < above)) above = h;
    }
  };
  bracket();
  double h = std::min(highest, highest - 1.1 * (skeleton_.stature - target));
  for (int iteration = 0; iteration < 12; ++iteration) {
    if (below >= 0.0 && above >= 0.0) {
      // between the two, linearly (a hair low)
      const double t = (target - Sample(below).top) / (Sample(above).top - Sample(below).top);
      h = below + std::clamp(t, 0.0, 1.0) * (above - below) - 0.002;
      if (h <= below + 1e-4) h = below;
    } else if (below >= 0.0) {
      h = std::min(highest, below + (target - Sample(below).top));
    } else if (above >= 0.0) {
      h = above - 1.1 * (Sample(above).top - target);
    }
    const CrouchSample& sample = Sample(h);
    if (!sample.ok) {
      // too deep: the lowest crouch that works decides
      auto lowest = LowestCrouch(h);
      if (!lowest) {
        return MakeError(ErrorCode::kInfeasible,
                         under + ": crouch-walk does not work for this body at any hip height up to " + Metres(highest));
      }
      if (Sample(*lowest).top > target) return too_low(*lowest);
      bracket();
      if (below < 0.0) below = *lowest;
      continue;
    }
    const double miss = target - sample.top;  // > 0: room to spare
    if (miss >= 0.0 && (miss < 0.01 || h >= highest - 1e-9)) {
      hip_heights_[key] = h;
      return h;
    }
    bracket();
  }
  if (below < 0.0) return MakeError(ErrorCode::kInfeasible, under + ": no crouch found under " + Metres(clearance));
  hip_heights_[key] = below;
  return below;
}

// how far from the feet the body reaches, horizontally, with any part that comes within the margin
// of `clearance`, while squatting to `hip_height` (and rising from it: the same frames)
double Planner::TransitionReach(double hip_height, double clearance) {
  const auto key = std::make_pair(int(std::lround(hip_height * 1000)), int(std::lround(clearance * 1000)));
  if (auto it = reaches_.find(key); it != reaches_.end()) return it->second;
  std::vector<ParamSetting> settings = SettingsOf("squat").values;
  const std::vector<ParamSetting> posture = CrouchPosture(hip_height);
  settings.insert(settings.end(), posture.begin(), posture.end());
  double reach = radius_;
  if (auto clip = GenerateMotion("squat", skeleton_, settings, Trial())) {
    ForEachPosedFrame(*clip, [&](std::span<const Capsule> caps) {
      reach = std::max(reach, HorizontalReach(caps, clearance - scene_.margin));
    });
  }
  reaches_[key] = reach;
  return reach;
}

// lowest underside of the overhead obstacles within the body's reach of a -> b (+inf when none)
double Planner::WalkClearance(const Vec2& a, const Vec2& b, std::string* under) {
  double clearance = kInf;
  for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
    const Obstacle& o = scene_.obstacles[i];
    if (o.kind != ObstacleKind::kOverhead) continue;
    const Rect r = Rect::FromBox(o.box, radius_, int(i));
    const auto [t0, t1] = r.Clip(a, b);
    if ((t1 - t0) * (b - a).norm() > 1e-6 && o.underside() < clearance) {
      clearance = o.underside();
      *under = "'" + o.name + "'";
    }
  }
  return clearance;
}

// the stretches of a -> b where the body meets a low overhead obstacle, by where they begin (for
// the route's time estimate; Generate finds the crouched stretches along the whole path)
std::vector<Crouch> Planner::CrouchesAlong(const Vec2& a, const Vec2& b) {
  const double length = (b - a).norm();
  std::vector<Crouch> crouches;
  for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
    const Obstacle& o = scene_.obstacles[i];
    if (!LowOverhead(o)) continue;
    const Rect body = Rect::FromBox(o.box, radius_ + extra_[i], int(i));
    const auto [t0, t1] = body.Clip(a, b);
    if (t0 >= t1) continue;
    Crouch c;
    c.clearance = o.underside();
    c.under = "'" + o.name + "'";
    c.from = t0 * length;
    c.to = t1 * length;
    crouches.push_back(c);
  }
  std::sort(crouches.begin(), crouches.end(), [](const Crouch& x, const Crouch& y) { return x.from < y.from; });
  return crouches;
}

Status Planner::AddMotion(SequenceBuilder* builder, const std::string& motion, std::vector<ParamSetting> settings,
                          const std::string& why) {
  const Vec3 start = builder->position();
  const double heading = builder->heading();
  std::vector<ParamSetting> all = SettingsOf(motion).values;
  all.insert(all.end(), settings.begin(), settings.end());
  const auto started = std::chrono::steady_clock::now();
  const int clip_frame = planned_.empty() ? 0 : planned_.back().last_frame;
  auto part = builder->Add({motion, all,
                            scene_.source + ": the " + motion + " at " + Point(Vec2(start.x(), start.z())) + " (clip frame " +
                                std::to_string(clip_frame) + " on)"});
  if (debug_) {
    std::fprintf(stderr, "  %-12s %s %6.0f us\n", motion.c_str(), part ? "ok  " : "fail",
                 std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - started).count());
  }
  if (!part) return part.error();
  PlannedMotion m;
  m.motion = motion;
  m.parameters = (*part)->motions.front().parameters;
  m.first_frame = planned_.empty() ? 0 : planned_.back().last_frame;
  m.last_frame = m.first_frame + int((*part)->frames.size()) - 1;
  m.start_position = Vec2(start.x(), start.z());
  m.end_position = Vec2(builder->position().x(), builder->position().z());
  m.start_heading = heading;
  m.end_heading = builder->heading();
  m.reason = why;
  planned_.push_back(m);
  CheckParts(builder->joined(), 2);
  return {};
}

// The collision check, part by part while their frames are fresh in memory: every part but the
// last `keep` (whether a chair is exempt depends on the motions up to two after it). Each part's
// first frame is the one before's last, checked with it.
void Planner::CheckParts(const Clip& clip, std::size_t keep) {
  if (!objects_ready_) {
    for (const Obstacle& o : scene_.obstacles) obstacle_objects_.push_back({o.name, o.box, {}});
    chairs_only_ = scene_;
    chairs_only_.obstacles.clear();
    objects_ready_ = true;
  }
  while (checked_ + keep < planned_.size()) {
    // the obstacles, then the chairs with the frames they are exempt in so far (not copied per part)
    std::vector<CollisionObject>& objects = obstacle_objects_;
    objects.resize(scene_.obstacles.size());
    if (!chairs_only_.chairs.empty()) {
      std::vector<CollisionObject> chairs = SceneCollisionObjects(chairs_only_, clip);
      objects.insert(objects.end(), chairs.begin(), chairs.end());
    }
    const PlannedMotion& m = planned_[checked_];
    const int first = checked_ == 0 ? m.first_frame : m.first_frame + 1;
    MergeCollisionReport(&collisions_, CheckClipCollisions(clip, capsules_, objects, scene_.margin, first, m.last_frame,
                                                           collisions_.min_distance));
    ++checked_;
  }
}

Status Planner::AddTurn(SequenceBuilder* builder, double heading, const std::string& why, const Crouch* crouched) {
  const double delta = WrapAngle(heading - builder->heading());
  if (std::abs(delta) < kTurnThreshold) return {};
  if (crouched != nullptr) {
    std::vector<ParamSetting> settings = CrouchPosture(crouched->hip_height);
    settings.push_back({"angle", FormatExact(RadiansToDegrees(delta))});
    return AddMotion(builder, "crouch-turn", settings,
                     why + ", " + CrouchWhy(*crouched) + ": heading " + Degrees(WrapAngle(builder->heading())) + " -> " +
                         Degrees(WrapAngle(heading)));
  }
  // standing to turn: nothing low overhead
  const Vec2 here(builder->position().x(), builder->position().z());
  if (UnderLow(here)) {
    for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
      const Obstacle& o = scene_.obstacles[i];
      if (!LowOverhead(o) || !Rect::FromBox(o.box, radius_ + extra_[i], int(i)).Inside(here)) continue;
      return MakeError(ErrorCode::kInfeasible,
                       scene_.source + ": the path turns at " + Point(here) + " under " + SourceName(scene_, int(i)) +
                           " (underside " + Metres(o.underside()) + ", standing needs " + Metres(StandingNeed()) +
                           "): the character would have to stand there to turn");
    }
  }
  return AddMotion(builder, "turn", {{"angle", FormatExact(RadiansToDegrees(delta))}},
                   why + ": heading " + Degrees(WrapAngle(builder->heading())) + " -> " + Degrees(WrapAngle(heading)));
}

Status Planner::AddWalk(SequenceBuilder* builder, double length, const std::string& why) {
  if (length < 1e-3) return {};  // (under a millimetre: rounding, not a walk)
  if (length < kMinWalkStep) {
    notes_.push_back("a walk of " + FormatFixed(length, 3) + " m" + " at " + Point(Vec2(builder->position().x(), builder->position().z())) +
                     " is shorter than the shortest step (" + Metres(kMinWalkStep) + ") and was left out");
    return {};
  }
  const Settings& walk = SettingsOf("walk");
  const double preferred =
      std::clamp(walk.Number("step_length").value_or(0.65 * Scale()), kMinWalkStep, kMaxWalkStep * Scale());
  // a walk has at most kMaxSteps steps: a longer stretch is walked in parts of kMaxSteps / 2
  if (length > kMaxSteps * preferred) {
    const double part = 0.5 * kMaxSteps * preferred;
    if (Status s = AddWalk(builder, part, why); !s) return s;
    return AddWalk(builder, length - part, why);
  }
  const double standing = RadiansToDegrees(WalkStandingAngle(skeleton_));
  const double leg = WalkLegLength(skeleton_);
  const int n0 = std::max(1, int(std::lround(length / preferred)));
  Error last;
  for (int n : StepCountsNear(n0)) {
    const double s = length / n;
    if (s < kMinWalkStep || s > kMaxWalkStep * Scale()) continue;
    std::vector<ParamSetting> settings = {{"steps", std::to_string(n)}, {"step_length", FormatExact(s)}};
    // short steps: the leg angles and the heel's lift come down with the angle between the legs
    const double half = RadiansToDegrees(std::asin(std::min(1.0, s / (2.0 * leg))));
    const double forward = walk.Number("forward_angle").value_or(8.0);
    const double backward = walk.Number("backward_angle").value_or(12.0);
    // (the paper's gait only: the natural walk scales its own curves to the step)
    if (WalkIsPaper(walk)) {
      if (forward >= half - 0.5 && !walk.Has("forward_angle")) {
        settings.push_back({"forward_angle", FormatExact(standing + 0.5 * (half - standing))});
      }
      if (backward >= half - 0.5 && !walk.Has("backward_angle")) settings.push_back({"backward_angle", FormatExact(0.75 * half)});
      if (s < 0.4 && !walk.Has("step_height")) settings.push_back({"step_height", FormatExact(std::max(0.02, 0.2 * s))});
    }
    const Status added =
        AddMotion(builder, "walk", settings, why + "; " + Steps(n) + " of " + FormatFixed(s, 3) + " m fit " + Metres(length));
    if (added) return {};
    last = added.error();
    if (std::getenv("IMHAP_DEBUG_PLAN")) std::fprintf(stderr, "walk n=%d: %s\n", n, last.message.c_str());
  }
  return MakeError(ErrorCode::kInfeasible, scene_.source + ": no walk covers " + Metres(length) + " from " +
                                               Point(Vec2(builder->position().x(), builder->position().z())) +
                                               (last.message.empty() ? "" : ": " + last.message));
}

std::string Planner::CrouchWhy(const Crouch& crouch) const {
  return "under " + crouch.under + " (underside " + Metres(crouch.clearance) + "; standing needs " +
         Metres(StandingNeed()) + ")";
}

// the crouch's posture: the depth, and the ankles and arms as the scene sets them for crouch-walk
// (or else for the squat), so that every motion of a crouched stretch has the same posture
std::vector<ParamSetting> Planner::CrouchPosture(double hip_height) {
  std::vector<ParamSetting> posture = {{"hip_height", FormatExact(hip_height)}};
  for (const char* name : {"ankle_dorsiflexion", "arm_flexion"}) {
    auto v = SettingsOf("crouch-walk").Number(name);
    if (!v) v = SettingsOf("squat").Number(name);
    if (v) posture.push_back({name, FormatExact(*v)});
  }
  return posture;
}

Status Planner::AddCrouchWalk(SequenceBuilder* builder, double length, const Crouch& crouch) {
  if (length < 1e-3) return {};  // (under a millimetre: rounding, not a walk)
  if (length < kShortestCrouch) {
    notes_.push_back("a crouch-walk of " + FormatFixed(length, 3) + " m" + " at " + Point(Vec2(builder->position().x(), builder->position().z())) +
                     " is shorter than crouch-walk's shortest step (" + Metres(kShortestCrouch) + ") and was left out");
    return {};
  }
  const std::string why = CrouchWhy(crouch);
  const double preferred = std::clamp(SettingsOf("crouch-walk").Number("step_length").value_or(0.40 * Scale()),
                                      kMinCrouchStep, kMaxCrouchStep * Scale());
  if (length > kMaxSteps * preferred) {
    const double part = 0.5 * kMaxSteps * preferred;
    if (Status s = AddCrouchWalk(builder, part, crouch); !s) return s;
    return AddCrouchWalk(builder, length - part, crouch);
  }
  const int n0 = std::max(1, int(std::lround(length / preferred)));
  Error last;
  for (int n : StepCountsNear(n0)) {
    const double s = length / n;
    if ((s < kMinCrouchStep && n > 1) || s > kMaxCrouchStep * Scale()) continue;
    std::vector<ParamSetting> settings = CrouchPosture(crouch.hip_height);
    settings.push_back({"steps", std::to_string(n)});
    settings.push_back({"step_length", FormatExact(s)});
    const Status added = AddMotion(builder, "crouch-walk", settings,
                                   why + ": hip_height " + Metres(crouch.hip_height) + " keeps the body's top " +
                                       Metres(scene_.margin) + " under it; " + Steps(n) + " of " +
                                       FormatFixed(s, 3) + " m fit " + Metres(length));
    if (added) return {};
    last = added.error();
  }
  return MakeError(ErrorCode::kInfeasible, scene_.source + ": no crouch-walk covers " + Metres(length) + " under " +
                                               crouch.under + (last.message.empty() ? "" : ": " + last.message));
}

// Time to follow a path, for choosing between routes: walking, crouching and their transitions,
// at the default speeds scaled by the body's size; each low overhead obstacle met on a segment
// costs a squat and a rise (3 s) and about 0.5 m of crouching either side; each 45 deg of corner
// costs a pair of turning steps (0.9 s).
double Planner::EstimateTime(const std::vector<Vec2>& path) {
  const double walk_speed = kWalkSpeed * Scale(), crouch_speed = kCrouchSpeed * Scale();
  double time = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double length = (path[i + 1] - path[i]).norm();
    double crouched = 0.0;
    for (const Crouch& c : CrouchesAlong(path[i], path[i + 1])) {
      crouched += c.to - c.from + 1.0;  // the transitions reach about 0.5 m either side
      time += 3.0;                      // squat and rise
    }
    crouched = std::min(crouched, length);
    time += (length - crouched) / walk_speed + crouched / crouch_speed;
    if (i > 0) {
      const Vec2 d0 = path[i] - path[i - 1], d1 = path[i + 1] - path[i];
      const double turn = std::abs(WrapAngle(DirectionHeading(d1) - DirectionHeading(d0)));
      time += std::ceil(turn / DegreesToRadians(45.0) - 1e-9) * 0.9;
    }
  }
  return time;
}

// is standing at p under a low overhead obstacle?
bool Planner::UnderLow(const Vec2& p) const {
  for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
    const Obstacle& o = scene_.obstacles[i];
    if (LowOverhead(o) && Rect::FromBox(o.box, radius_ + extra_[i], int(i)).Inside(p)) return true;
  }
  return false;
}

Expected<Plan> Planner::Run() {
  if (Status v = Validate(); !v) return v.error();
  if (Status fps = CheckFps(GenerateOptions{scene_.fps}); !fps) return MakeError(fps.error().code, scene_.source + ": fps: " + fps.error().message);
  half_width_ = BodyHalfWidth(capsules_, skeleton_);
  radius_ = half_width_ + scene_.margin;
  extra_.assign(scene_.obstacles.size() + scene_.chairs.size(), 0.0);
  lower_.assign(scene_.obstacles.size(), 0.0);
  standing_top_ = skeleton_.stature;
  if (std::any_of(scene_.obstacles.begin(), scene_.obstacles.end(), [](const Obstacle& o) { return o.kind == ObstacleKind::kOverhead; })) {
    std::vector<ParamSetting> settings = SettingsOf("walk").values;
    settings.push_back({"steps", "2"});
    if (auto walk = GenerateMotion("walk", skeleton_, settings, GenerateOptions{30.0, false})) {
      // (a hair above the sampled frames, for the frames between)
      ForEachPosedFrame(*walk, [&](std::span<const Capsule> caps) { standing_top_ = std::max(standing_top_, CapsulesTop(caps) + 0.002); });
    }
  }
  Stamp("setup");
  // which low overhead obstacles a crouch gets under at all
  too_low_.assign(scene_.obstacles.size(), std::string());
  for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
    if (!LowOverhead(scene_.obstacles[i])) continue;
    auto h = HipHeightFor(scene_.obstacles[i].underside(), SourceName(scene_, int(i)));
    if (!h) too_low_[i] = h.error().message;
  }

  // where the character first and last stands, and the points the route must pass
  Vec2 first = scene_.start.position, last;
  double first_heading = scene_.start.heading;
  const SceneChair* start_chair = nullptr;
  const SceneChair* goal_chair = nullptr;
  // a chair's place for standing up or sitting down: where the feet are, in front of its seat
  auto chair_feet = [&](const std::string& name, const char* field, const char* motion,
                        const SceneChair** chair) -> Expected<Vec2> {
    *chair = scene_.FindChair(name);
    if (*chair == nullptr) return MakeError(ErrorCode::kNotFound, scene_.source + ": " + field + ": no chair named '" + name + "'");
    auto edge = ChairEdge(**chair, motion);
    if (!edge) return edge.error();
    return Vec2((*chair)->front_edge() - *edge * HeadingDirection((*chair)->facing));
  };
  if (scene_.start.seated_on) {
    auto feet = chair_feet(*scene_.start.seated_on, "start.seated_on", "stand-up", &start_chair);
    if (!feet) return feet.error();
    first = *feet;
    first_heading = start_chair->facing;
  }
  if (scene_.goal.sit_on) {
    auto feet = chair_feet(*scene_.goal.sit_on, "goal.sit_on", "sit-down", &goal_chair);
    if (!feet) return feet.error();
    last = *feet;
  } else {
    last = scene_.goal.position;
  }

  // after a replan, a failure is the earlier collision's: the replan could not keep clear of it
  std::string collision;
  const std::vector<double> no_growth(extra_.size(), 0.0);
  for (int attempt = 0;; ++attempt) {
    auto fail = [&](const Error& e) -> Error {
      if (collision.empty()) return e;
      return MakeError(ErrorCode::kInfeasible, collision + "; planning again to keep further from it failed: " + e.message);
    };
    const std::vector<Rect> rects = BlockingRects(false, radius_, extra_);
    // (the places themselves are checked against the footprints as the scene has them)
    const std::vector<Rect> free_rects = BlockingRects(false, radius_, no_growth);
    // a chair is left (and approached) straight out of its front, far enough to be clear of it
    auto way_out = [&](const SceneChair& chair, const Vec2& feet, const std::string& what) -> Expected<Vec2> {
      const int source = int(scene_.obstacles.size() + (&chair - scene_.chairs.data()));
      const double in_front = (feet - chair.position).dot(HeadingDirection(chair.facing));
      const double clear = 0.5 * chair.seat_depth + radius_ + extra_[source] + 0.01 - in_front;
      const Vec2 out = feet + std::max(clear, 2.0 * kMinWalkStep) * HeadingDirection(chair.facing);
      if (const Rect* r = Blocker(rects, feet, out, source)) {
        return MakeError(ErrorCode::kInfeasible, scene_.source + ": " + what + " chair '" + chair.name + "' (" + chair.where +
                                                     "): the way in front of it, " + Point(feet) + " to " + Point(out) +
                                                     ", is blocked by " + SourceName(scene_, r->source));
      }
      return out;
    };
    // an end of the route: in front of its chair, or the place itself, which must be free
    auto end_point = [&](const SceneChair* chair, const Vec2& feet, const char* what, const char* chair_what) -> Expected<Vec2> {
      if (chair != nullptr) {
        auto out = way_out(*chair, feet, chair_what);
        if (!out) return fail(out.error());
        return *out;
      }
      if (Status free = CheckFree(feet, free_rects, what); !free) return free.error();
      return feet;
    };
    std::vector<Vec2> points;
    auto start_point = end_point(start_chair, first, "start", "start: standing up from");
    if (!start_point) return start_point.error();
    points.push_back(*start_point);
    for (std::size_t i = 0; i < scene_.waypoints.size(); ++i) {
      if (Status free = CheckFree(scene_.waypoints[i], free_rects, "waypoints[" + std::to_string(i) + "]"); !free) {
        return free.error();
      }
      points.push_back(scene_.waypoints[i]);
    }
    auto goal_point = end_point(goal_chair, last, "goal", "goal: sitting down on");
    if (!goal_point) return goal_point.error();
    points.push_back(*goal_point);
    // standing at the start and the goal needs the standing clearance
    for (const auto& [p, what] : {std::pair{first, std::string("start")}, std::pair{last, std::string("goal")}}) {
      for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
        const Obstacle& o = scene_.obstacles[i];
        if (LowOverhead(o) && Rect::FromBox(o.box, radius_, int(i)).Inside(p)) {
          return MakeError(ErrorCode::kInfeasible, scene_.source + ": " + what + " " + Point(p) + " is under " +
                                                       SourceName(scene_, int(i)) + " (underside " + Metres(o.underside()) +
                                                       "), too low to stand: standing needs " + Metres(StandingNeed()));
        }
      }
    }

    // under the overhead obstacles, or around them: the quicker
    Stamp("crouch heights, points");
    auto under = Route(points, rects);
    if (!under) return fail(under.error());
    std::vector<Vec2> route = *under;
    const bool any_low = std::any_of(scene_.obstacles.begin(), scene_.obstacles.end(), [&](const Obstacle& o) {
      return LowOverhead(o) && too_low_[&o - scene_.obstacles.data()].empty();
    });
    const auto total_length = [](const std::vector<Vec2>& path) {
      double length = 0.0;
      for (std::size_t i = 0; i + 1 < path.size(); ++i) length += (path[i + 1] - path[i]).norm();
      return length;
    };
    const double time_under = EstimateTime(route);
    std::string choice = "one route: " + Metres(total_length(route)) + ", about " + FormatFixed(time_under, 1) + " s";
    if (any_low) {
      const std::vector<Rect> around_rects = BlockingRects(true, radius_, extra_);
      // (only a way around short enough to be quicker can win: walking it all takes at least its length
      // over the walking speed)
      auto around = Route(points, around_rects, time_under * kWalkSpeed * Scale());
      if (!around && around.error().code == ErrorCode::kLimit) return around.error();
      if (around) {
        const double time_around = EstimateTime(*around);
        const std::string both = "under the overhead obstacles " + Metres(total_length(route)) + " in about " +
                                 FormatFixed(time_under, 1) + " s, around them " + Metres(total_length(*around)) +
                                 " in about " + FormatFixed(time_around, 1) + " s";
        if (time_around <= time_under) {
          route = *around;
          choice = "around the overhead obstacles, the quicker: " + both;
        } else {
          choice = "under the overhead obstacles, the quicker: " + both;
        }
      } else {
        choice = "under the overhead obstacles: there is no way around them that is quicker";
      }
    }
    std::vector<Vec2> path;
    if (start_chair != nullptr) path.push_back(first);
    path.insert(path.end(), route.begin(), route.end());
    if (goal_chair != nullptr) path.push_back(last);
    path = Simplify(path);
    if (std::getenv("IMHAP_DEBUG_PLAN")) {
      for (const Vec2& p : path) std::fprintf(stderr, "path %s\n", Point(p).c_str());
    }

    if (debug_) std::fprintf(stderr, "(search work so far    %9llu)\n", static_cast<unsigned long long>(search_work_));
    Stamp("routes");
    auto plan = Generate(path, start_chair, goal_chair, first, first_heading);
    if (!plan) return fail(plan.error());
    plan->route_choice = choice;
    plan->goal = last;
    if (plan->collisions.frames_below_margin == 0) return plan;
    // too close somewhere: keep further from that obstacle and plan again
    const CollisionReport& hit = plan->collisions;
    int source = -1;
    for (std::size_t i = 0; i < scene_.obstacles.size(); ++i) {
      if (scene_.obstacles[i].name == hit.object) source = int(i);
    }
    for (std::size_t c = 0; c < scene_.chairs.size(); ++c) {
      if (hit.object == scene_.chairs[c].name || hit.object == scene_.chairs[c].name + " backrest") {
        source = int(scene_.obstacles.size() + c);
      }
    }
    std::string motion;
    // (a frame two motions share is the first one's end)
    for (const PlannedMotion& m : plan->motions) {
      if (hit.frame >= m.first_frame && hit.frame <= m.last_frame) {
        motion = m.motion;
        break;
      }
    }
    collision = scene_.source + ": the motion comes " +
                (hit.min_distance < 0 ? Metres(-hit.min_distance) + " into " : "within " + Metres(hit.min_distance) + " of ") +
                (source >= 0 ? SourceName(scene_, source) : "'" + hit.object + "'") + " at frame " + std::to_string(hit.frame) +
                " (" + motion + ", " + hit.segment + "); the margin is " + Metres(scene_.margin);
    // standing up from a chair or sitting down on one happens where the chair is: no other route helps
    if (motion == "stand-up" || motion == "sit-down") {
      return MakeError(ErrorCode::kInfeasible, collision + "; the " + motion + " is where the chair is: move the chair or the obstacle");
    }
    if (attempt >= kReplans || source < 0) return MakeError(ErrorCode::kInfeasible, collision);
    double shortfall = scene_.margin - hit.min_distance + 0.02;
    const bool crouched = motion == "crouch-walk" || motion == "crouch-turn" || motion == "squat" || motion == "rise";
    const bool overhead = source < int(scene_.obstacles.size()) && scene_.obstacles[source].kind == ObstacleKind::kOverhead;
    if (crouched && !overhead) {
      // crouched, the arms reach forward beyond the clearance radius: keep clear by all of it
      shortfall = std::max(shortfall, CrouchReach() - radius_ - extra_[source]);
    }
    extra_[source] += shortfall;
    // an overhead obstacle met standing, or with the top of a crouch, is taken as that much lower
    if (overhead && motion != "squat" && motion != "rise") lower_[source] += shortfall;
    replan_notes_.push_back("attempt " + std::to_string(attempt + 1) + ": the " + motion + " at frame " + std::to_string(hit.frame) +
                     (hit.min_distance < 0.0 ? " came " + Metres(-hit.min_distance) + " into '" : " came within " + Metres(hit.min_distance) + " of '") +
                     hit.object + "' (" + hit.segment +
                     "); planned again keeping " + Metres(shortfall) + " further from it");
  }
}

// One straight piece of the path, walked or crouched.
struct Piece {
  int segment = 0;
  double from = 0.0, to = 0.0;  // m along the segment
  bool crouched = false;
  Crouch crouch;
  int run = -1;  // crouched pieces joined across corners share a run (one squat, one rise, one depth)
};

Expected<Plan> Planner::Generate(const std::vector<Vec2>& path, const SceneChair* start_chair,
                                 const SceneChair* goal_chair, const Vec2& first, double first_heading) {
  planned_.clear();
  stretches_.clear();
  checked_ = 0;
  collisions_ = CollisionReport{};
  notes_.clear();

  // the crouched stretches, in distance along the whole path: for every low overhead obstacle, each
  // stretch where the body meets it, widened to the stretch of the path around it from which
  // squatting and rising do not reach it (through corners too: the character then turns crouched);
  // merged where there is no room to stand up between them
  std::vector<double> at(path.size(), 0.0);  // path distance of each corner
  for (std::size_t i = 1; i < path.size(); ++i) at[i] = at[i - 1] + (path[i] - path[i - 1]).norm();
  const double total = at.back();
  // the parts of the path inside a rectangle, as merged path-distance intervals
  auto inside = [&](const Rect& r) {
    std::vector<std::pair<double, double>> parts;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const double length = at[i + 1] - at[i];
      if (length < 1e-12) continue;
      const auto [t0, t1] = r.Clip(path[i], path[i + 1]);
      if (t0 >= t1) continue;
      const double lo = at[i] + t0 * length, hi = at[i] + t1 * length;
      if (!parts.empty() && lo <= parts.back().second + 1e-9) {
        parts.back().second = std::max(parts.back().second, hi);
      } else {
        parts.push_back({lo, hi});
      }
    }
    return parts;
  };
  std::vector<Crouch> crouches;
  for (std::size_t k = 0; k < scene_.obstacles.size(); ++k) {
    const Obstacle& o = scene_.obstacles[k];
    if (!LowOverhead(o)) continue;
    const std::vector<std::pair<double, double>> must = inside(Rect::FromBox(o.box, radius_ + extra_[k], int(k)));
    if (must.empty()) continue;
    auto h = HipHeightFor(Underside(o), SourceName(scene_, int(k)));
    if (!h) return MakeError(h.error().code, scene_.source + ": " + h.error().message);
    const double reach = TransitionReach(*h, o.underside());
    const std::vector<std::pair<double, double>> zone = inside(Rect::FromBox(o.box, reach + extra_[k], int(k)));
    for (const auto& [lo, hi] : must) {
      Crouch c;
      c.from = lo;
      c.to = hi;
      for (const auto& [zlo, zhi] : zone) {
        if (zlo <= lo + 1e-9 && zhi >= hi - 1e-9) {
          c.from = zlo;
          c.to = zhi;
        }
      }
      c.clearance = o.underside();
      c.under = "'" + o.name + "'";
      c.hip_height = *h;
      crouches.push_back(c);
    }
  }
  std::sort(crouches.begin(), crouches.end(), [](const Crouch& x, const Crouch& y) { return x.from < y.from; });
  std::vector<Crouch> runs;
  for (const Crouch& c : crouches) {
    if (!runs.empty() && c.from < runs.back().to + 2.0 * kMinWalkStep) {
      Crouch& m = runs.back();
      m.to = std::max(m.to, c.to);
      m.clearance = std::min(m.clearance, c.clearance);
      m.hip_height = std::min(m.hip_height, c.hip_height);
      if (m.under.find(c.under) == std::string::npos) m.under += " and " + c.under;
    } else {
      runs.push_back(c);
    }
  }
  // no walk shorter than the shortest step before or after a crouch: crouch from the corner (or
  // the start) instead, or on to it
  for (std::size_t r = 0; r < runs.size(); ++r) {
    Crouch& c = runs[r];
    c.from = std::max(0.0, c.from);
    c.to = std::min(total, c.to);
    const double before = r == 0 ? 0.0 : runs[r - 1].to;
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (at[i] >= before - 1e-9 && at[i] < c.from && c.from - at[i] < kMinWalkStep) c.from = at[i];
      if (at[i] > c.to && at[i] - c.to < kMinWalkStep) c.to = at[i];
    }
    if (c.from - before < kMinWalkStep) c.from = before;
    if (total - c.to < kMinWalkStep) c.to = total;
  }
  // the pieces: each segment split where a crouch begins or ends
  std::vector<Piece> pieces;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double length = at[i + 1] - at[i];
    if (length < 1e-9) continue;
    std::vector<double> cuts = {0.0, length};
    for (const Crouch& c : runs) {
      for (double d : {c.from, c.to}) {
        if (d > at[i] + 1e-9 && d < at[i + 1] - 1e-9) cuts.push_back(d - at[i]);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      Piece piece{int(i), cuts[k], cuts[k + 1], false, {}, -1};
      const double middle = at[i] + 0.5 * (cuts[k] + cuts[k + 1]);
      for (std::size_t r = 0; r < runs.size(); ++r) {
        if (middle > runs[r].from && middle < runs[r].to) {
          piece.crouched = true;
          piece.crouch = runs[r];
          piece.run = int(r);
        }
      }
      pieces.push_back(piece);
    }
  }
  const std::vector<Crouch>& run_crouch = runs;

  // (a plan of more than kMaxFrames frames is refused before it is made: hundreds of megabytes)
  const double estimate = EstimateTime(path) * scene_.fps;
  if (estimate > kMaxFrames) {
    return MakeError(ErrorCode::kOutOfRange, scene_.source + ": the route is " + Metres(at.back()) + " long, about " +
                                                 FormatNumber(std::round(estimate)) + " frames at " + FormatNumber(scene_.fps) +
                                                 " fps: more than the " + std::to_string(kMaxFrames) +
                                                 " frames a plan may have (lower the fps or shorten the route)");
  }
  SequenceBuilder builder(skeleton_, Trial(), GroundToWorld(first), first_heading, false);
  builder.ReserveFrames(std::size_t(std::min(1.5 * estimate + 600.0, double(kMaxFrames))));
  auto here = [&] { return Vec2(builder.position().x(), builder.position().z()); };
  if (start_chair != nullptr) {
    if (Status s = AddMotion(&builder, "stand-up", ChairSettings(*start_chair, "stand-up"),
                             "the start: seated on chair '" + start_chair->name + "'");
        !s) {
      return MakeError(s.error().code, start_chair->where + ": " + s.error().message);
    }
  }
  int crouched_run = -1;  // the run the character is crouched in, or -1 standing
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& piece = pieces[k];
    const Vec2 a = path[piece.segment], b = path[piece.segment + 1];
    const Vec2 direction = (b - a).normalized();
    const Vec2 end = a + piece.to * direction;
    // stand up out of a crouch that ends here
    if (crouched_run >= 0 && piece.run != crouched_run) {
      if (Status s = AddMotion(&builder, "rise", CrouchPosture(run_crouch[crouched_run].hip_height),
                               "after the crouched stretch " + CrouchWhy(run_crouch[crouched_run]));
          !s) {
        return s.error();
      }
      crouched_run = -1;
    }
    // a segment's first piece turns onto it (from where the character actually is)
    if (k == 0 || pieces[k - 1].segment != piece.segment) {
      const Vec2 toward = b - here();
      // (a segment too short to walk is left out, and so is the turn onto it)
      const bool walked_only = !piece.crouched && (k + 1 == pieces.size() || pieces[k + 1].segment != piece.segment);
      if (walked_only && toward.norm() >= 1e-4 && toward.norm() < kMinWalkStep) {
        notes_.push_back("a walk of " + FormatFixed(toward.norm(), 3) + " m" + " from " + Point(here()) + " to " + Point(b) +
                         " is shorter than the shortest step (" + Metres(kMinWalkStep) + ") and was left out");
        continue;
      }
      if (toward.norm() > 1e-4) {
        const std::string why = k == 0 ? "the start: turning onto the path" : "a corner of the path at " + Point(here());
        if (Status s = AddTurn(&builder, DirectionHeading(toward), why, crouched_run >= 0 ? &run_crouch[crouched_run] : nullptr);
            !s) {
          return s.error();
        }
      }
    }
    const double length = (end - here()).dot(HeadingDirection(builder.heading()));
    PlanStretch stretch;
    stretch.from = here();
    stretch.to = end;
    if (piece.crouched) {
      const Crouch& run = run_crouch[piece.run];
      if (crouched_run < 0) {
        if (Status s = AddMotion(&builder, "squat", CrouchPosture(run.hip_height), "before the crouched stretch " + CrouchWhy(run));
            !s) {
          return s.error();
        }
        crouched_run = piece.run;
      }
      stretch.crouched = true;
      stretch.clearance = piece.crouch.clearance;
      stretch.under = piece.crouch.under;
      stretch.hip_height = run.hip_height;
      stretch.reason = "crouch-walk: under " + piece.crouch.under + " at " + Metres(piece.crouch.clearance) +
                       " a standing body (" + Metres(skeleton_.stature) + " + margin " + Metres(scene_.margin) +
                       ") does not fit";
      stretches_.push_back(stretch);
      Crouch c = piece.crouch;
      c.hip_height = run.hip_height;
      if (Status s = AddCrouchWalk(&builder, length, c); !s) return s.error();
    } else {
      std::string under;
      const double clearance = WalkClearance(stretch.from, end, &under);
      stretch.clearance = clearance;
      stretch.under = under;
      stretch.reason = std::isinf(clearance) ? "walk: nothing overhead"
                                             : "walk: the lowest overhead obstacle, " + under + ", is at " + Metres(clearance) +
                                                   ", above the standing body's " + Metres(skeleton_.stature) + " + margin " +
                                                   Metres(scene_.margin);
      stretches_.push_back(stretch);
      if (Status s = AddWalk(&builder, length, stretch.reason); !s) return s.error();
    }
  }
  if (crouched_run >= 0) {
    if (Status s = AddMotion(&builder, "rise", CrouchPosture(run_crouch[crouched_run].hip_height),
                             "after the crouched stretch " + CrouchWhy(run_crouch[crouched_run]));
        !s) {
      return s.error();
    }
  }
  if (goal_chair != nullptr) {
    if (Status s = AddTurn(&builder, goal_chair->facing, "the goal: turning the back to chair '" + goal_chair->name + "'"); !s) {
      return s.error();
    }
    if (Status s = AddMotion(&builder, "sit-down", ChairSettings(*goal_chair, "sit-down"),
                             "the goal: sitting down on chair '" + goal_chair->name + "'");
        !s) {
      return MakeError(s.error().code, goal_chair->where + ": " + s.error().message);
    }
  } else if (scene_.goal.heading) {
    if (Status s = AddTurn(&builder, *scene_.goal.heading, "the goal: facing the heading asked for"); !s) return s.error();
  }
  if (planned_.empty()) {
    return MakeError(ErrorCode::kInfeasible, scene_.source + ": nothing to do: the goal " + Point(path.back()) + " is " +
                                                 Metres((path.back() - path.front()).norm()) +
                                                 " from the start, less than the shortest step (" + Metres(kMinWalkStep) + ")");
  }
  Plan plan;
  plan.margin = scene_.margin;
  plan.path_method = "visibility graph over the corners of the obstacles' footprints grown by the clearance radius, A*";
  plan.path = path;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) plan.path_length += (path[i + 1] - path[i]).norm();
  plan.half_width = half_width_;
  plan.clearance_radius = radius_;
  // where it ends standing: before sitting down, or at the end
  Vec2 standing = here();
  if (goal_chair != nullptr && !planned_.empty()) standing = planned_.back().start_position;
  if (debug_) {
    double generating = 0.0;
    for (double us : builder.part_microseconds()) generating += us;
    std::fprintf(stderr, "(of which generating     %8.0f us)\n", generating);
  }
  Stamp("motions");
  auto clip = builder.Join();
  Stamp("join");
  if (!clip) return clip.error();
  plan.clip = std::move(*clip);
  plan.stretches = stretches_;
  plan.motions = planned_;
  plan.notes = replan_notes_;
  plan.notes.insert(plan.notes.end(), notes_.begin(), notes_.end());
  plan.goal_error = (standing - path.back()).norm();
  CheckParts(plan.clip, 0);
  plan.collisions = collisions_;
  Stamp("collisions");
  return plan;
}

}  // namespace

Expected<Plan> PlanScene(const Scene& scene, const Skeleton& skeleton) {
  Planner planner(scene, skeleton);
  return planner.Run();
}

}  // namespace imhap
