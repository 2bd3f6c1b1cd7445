// The animation dispatcher (the paper's global planner): from a scene and a goal to a motion plan
// and its clip.
//
// PlanScene finds a path from the start to the goal (through the waypoints) around the blocking
// obstacles and the chairs, chooses the motion for every stretch of it from the clearance above
// (walk where a standing body clears the overhead obstacles by the margin, crouch-walk at the
// highest hip height at which the top of the body's capsules clears them, squat before and rise
// after, crouch-turns at corners under them), turns at the corners,
// stands up from the start chair and sits down on the goal chair, fits the step counts and lengths
// so that the feet stop where each stretch ends, generates the motions one after the other
// (SequenceBuilder) and checks every frame's body capsules against the scene (collision.h).
//
// Path search: a visibility graph over the corners of the obstacles' footprints, each grown by
// the clearance radius (the body's half-width plus the margin) as a rectangle, searched with A*.
// The path is the shortest polyline that keeps the body's centre line outside every grown
// footprint; corners are where the character stops and turns. A uniform grid over the footprints,
// a sweep that looks for a node's edges only among the corners it may see, a search backward
// from the goal beside the A* and a raster of the free floor keep this fast for thousands of
// obstacles without changing a route (src/plan/footprint.h, docs/planner.md "The path").
#pragma once

#include <string>
#include <vector>

#include "imhap/core/clip.h"
#include "imhap/core/expected.h"
#include "imhap/scene/collision.h"
#include "imhap/scene/scene.h"

namespace imhap {

// A straight piece of the path done with one kind of motion.
struct PlanStretch {
  Vec2 from = Vec2::Zero(), to = Vec2::Zero();  // (x, z)
  bool crouched = false;
  double clearance = 0.0;  // m, lowest underside above the stretch (+inf when nothing is above)
  std::string under;       // the overhead obstacle(s) that set the clearance, or empty
  double hip_height = 0.0; // m, for crouched stretches
  std::string reason;
};

// One motion of the plan.
struct PlannedMotion {
  std::string motion;
  std::vector<RecordedParameter> parameters;
  int first_frame = 0, last_frame = 0;    // in the plan's clip, inclusive
  Vec2 start_position = Vec2::Zero(), end_position = Vec2::Zero();  // (x, z)
  double start_heading = 0.0, end_heading = 0.0;                    // rad
  std::string reason;  // why the planner chose it
};

struct Plan {
  std::string path_method;     // how the path was found
  std::vector<Vec2> path;      // (x, z) from where the character first stands to where it last stands
  double path_length = 0.0;    // m
  double half_width = 0.0;     // m, the body's half-width (capsules, rest pose)
  double clearance_radius = 0.0;  // m, half_width + margin: the path keeps this from blocking footprints
  std::string route_choice;    // why this route (under the overhead obstacles or around them)
  std::vector<PlanStretch> stretches;
  std::vector<PlannedMotion> motions;
  Vec2 goal = Vec2::Zero();    // where the plan had to end standing (x, z)
  double goal_error = 0.0;     // m, from there to where the character ends standing
  double margin = 0.0;         // m, the scene's margin the check kept
  CollisionReport collisions;  // every frame against every obstacle and chair
  Clip clip;
  std::vector<std::string> notes;
};

// Plans and generates. Fails with a message naming the place in the scene (the obstacle, the
// chair, the point) when the start, a waypoint or the goal is inside an obstacle, when no route
// exists, when an overhang is lower than the lowest crouch, when a chair does not suit the body,
// or when the generated clip would come closer to an obstacle than the margin (after planning
// again up to four times, keeping further from the obstacle it came too close to). Fails with
// ErrorCode::kLimit, before any work, for more than 20 000 obstacles and chairs, and when the
// path searches go over their work budget (20 million segment tests and grid cells, about 1 s).
Expected<Plan> PlanScene(const Scene& scene, const Skeleton& skeleton);

}  // namespace imhap
