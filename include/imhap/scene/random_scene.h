// Seeded random scenes: a long room with blocking boxes and overhead obstacles at several heights,
// for tests, benchmarks and synthetic motion data (the same seed gives the same scene).
#pragma once

#include <cstdint>

#include "imhap/scene/scene.h"

namespace imhap {

struct RandomSceneOptions {
  double length = 20.0;        // m, start (0, 0) to goal (0, length), heading +Z
  double width = 6.0;          // m, between the room's two long walls
  int blocking = 24;           // blocking boxes in the room (the two walls not counted)
  int overhead = 4;            // overhead obstacles across the room (ducts, beams, low tables)
  double min_underside = 1.2;  // m, the overhead obstacles' undersides are drawn from this range
  double max_underside = 2.0;
  double min_gap = 0.9;        // m, every box leaves at least this much of the width free
  std::string body = "adult-male";
};

// The room's four walls (1 m behind the start and beyond the goal), then up to `blocking` boxes (0.2-0.9 m wide and deep, 0.4-1.5 m
// high, turned at random) scattered so that each keeps min_gap from the others, the walls, the
// start and the goal (by bounding circles: a way between them always exists; a box that finds no
// room after 400 tries is left out), then `overhead` slabs across the whole width at random
// places and undersides. Standing start and goal.
Scene MakeRandomScene(const RandomSceneOptions& options, std::uint64_t seed);

}  // namespace imhap
