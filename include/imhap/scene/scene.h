// Scenes for the planner (docs/scenes.md): the floor, boxes that block or hang overhead, chairs,
// where the character starts and where it should go.
//
// Frames: the floor is y = 0; ground points are (x, z) in metres (Vec2(x, z)); headings, yaws and
// chair facings are radians about +Y inside the library (degrees in files), 0 = facing +Z,
// positive turning +Z toward +X (YawRotation).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "imhap/core/body.h"
#include "imhap/core/types.h"
#include "imhap/motion/params.h"

namespace imhap {

// An oriented box: `center` in world, full extents `size` along its own axes, turned by `yaw`
// about +Y.
struct Box {
  Vec3 center = Vec3::Zero();  // m
  Vec3 size = Vec3::Zero();    // m, full extents (x, y, z) before the yaw
  double yaw = 0.0;            // rad about +Y
};

enum class ObstacleKind {
  kBlocking,  // nothing passes: the path goes around it
  kOverhead,  // a table, a duct, a low ceiling: passable below its underside
};

struct Obstacle {
  std::string name;
  ObstacleKind kind = ObstacleKind::kBlocking;
  Box box;
  std::string where;  // the place in the file, e.g. "office.json: obstacles[1]"

  double underside() const { return box.center.y() - 0.5 * box.size.y(); }
};

// A chair: a seat block from the floor to seat_height and, when back_height > 0, a backrest
// along the rear edge of the seat.
struct SceneChair {
  std::string name;
  Vec2 position = Vec2::Zero();  // m, (x, z) of the seat's centre
  double facing = 0.0;           // rad, the way a seated person faces
  double seat_height = 0.45;     // m, seat surface above the floor
  double seat_depth = 0.42;      // m, front edge to rear edge
  double seat_width = 0.45;      // m
  double back_height = 0.40;     // m, backrest top above the seat (0: a stool)
  std::string where;

  // the middle of the seat's front edge on the floor, (x, z)
  Vec2 front_edge() const;
  // the seat block (floor to seat surface) and the backrest (size.y() == 0 when there is none)
  Box seat_box() const;
  Box back_box() const;
};

// Where the character starts: standing at `position` facing `heading`, or seated on a chair.
struct SceneStart {
  std::optional<std::string> seated_on;  // chair name
  Vec2 position = Vec2::Zero();
  double heading = 0.0;  // rad
};

// Where it should end: standing at `position` (facing the way it arrives, or `heading` when
// given), or seated on a chair.
struct SceneGoal {
  std::optional<std::string> sit_on;  // chair name
  Vec2 position = Vec2::Zero();
  std::optional<double> heading;  // rad
};

struct Scene {
  std::string source;                          // file name, for messages
  std::string description;                     // free text
  std::string body = "adult-male";             // preset name or body file path
  std::optional<BodyDescription> inline_body;  // "body" given as an object
  double fps = 60.0;
  double margin = 0.05;  // m, the least distance kept from every obstacle (path, head, capsules)
  SceneStart start;
  SceneGoal goal;
  std::vector<Vec2> waypoints;  // the path passes through these in order
  std::vector<Obstacle> obstacles;
  std::vector<SceneChair> chairs;
  // settings for the motions the planner uses, by motion name ("walk": step_length, cadence ...)
  std::vector<std::pair<std::string, std::vector<ParamSetting>>> motion_settings;

  const SceneChair* FindChair(const std::string& name) const;
};

// Ground (x, z) to a world point at height y.
inline Vec3 GroundToWorld(const Vec2& p, double y = 0.0) { return Vec3(p.x(), y, p.y()); }
// The unit ground direction (x, z) of a heading.
inline Vec2 HeadingDirection(double heading) { return Vec2(std::sin(heading), std::cos(heading)); }
// The heading of a ground direction (x, z).
inline double DirectionHeading(const Vec2& d) { return std::atan2(d.x(), d.y()); }

}  // namespace imhap
