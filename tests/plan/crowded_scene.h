// Crowded scenes for the planner's scaling tests and benchmarks (tests/plan, bench/plan_bench.cc):
// a field of many small blocking boxes on a jittered grid, the start outside one corner and the
// goal in a clearing in the field, either open or walled in by a ring of overlapping boxes.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "imhap/scene/scene.h"

namespace imhap::test {

struct CrowdedSceneOptions {
  int boxes = 1000;        // obstacles in all (the ring's included)
  bool walled_in = false;  // a ring of boxes around the goal's clearing, with no gap
  double spacing = 1.8;    // m, between the field's grid points (0.75 m or more stay free between boxes)
  // the goal's grid point as a fraction of the field from the start's corner (0.5: the middle)
  double goal_at = 0.5;
  std::uint64_t seed = 1;
};

// Boxes 0.3-0.6 m wide and deep (turned at random, 0.1 m jitter) on a square grid of `spacing`,
// the 3 x 3 grid points around the goal left free (the clearing); walled in, the clearing is
// ringed by 0.5 m boxes 0.45 m apart (a square of 3 spacings a side). The start is 1.5 m outside
// the field's first corner, facing +Z; every place and size is rounded to 0.1 mm and 0.1 deg.
inline Scene MakeCrowdedScene(const CrowdedSceneOptions& options) {
  std::mt19937_64 rng(options.seed);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * (double(rng() >> 11) * 0x1.0p-53); };
  const auto tenth_mm = [](double v) { return std::round(v * 1e4) / 1e4; };
  Scene scene;
  scene.source = "crowded scene (" + std::to_string(options.boxes) + (options.walled_in ? " boxes, goal walled in)" : " boxes)");
  const double s = options.spacing;
  auto add = [&](const std::string& name, const Vec2& c, double sx, double sz, double yaw) {
    Obstacle o;
    o.name = name;
    o.kind = ObstacleKind::kBlocking;
    o.box.center = Vec3(tenth_mm(c.x()), 0.5, tenth_mm(c.y()));
    o.box.size = Vec3(tenth_mm(sx), 1.0, tenth_mm(sz));
    o.box.yaw = DegreesToRadians(std::round(RadiansToDegrees(yaw) * 10.0) / 10.0);
    o.where = scene.source + ": " + name;
    scene.obstacles.push_back(o);
  };
  // the ring: 4 sides of 3 s, boxes every 0.45 m (0.05 m overlap)
  std::vector<std::pair<Vec2, Vec2>> ring;  // (centre, size)
  if (options.walled_in) {
    const int per_side = int(std::ceil(3.0 * s / 0.45));
    const double half = 1.5 * s;
    for (int side = 0; side < 4; ++side) {
      for (int k = 0; k < per_side; ++k) {
        const double t = -half + 0.45 * k;
        const Vec2 along = side == 0 ? Vec2(t, -half) : side == 1 ? Vec2(half, t) : side == 2 ? Vec2(-t, half) : Vec2(-half, -t);
        ring.push_back({along, Vec2(0.5, 0.5)});
      }
    }
  }
  const int field = std::max(0, options.boxes - int(ring.size()));
  // the grid: enough points for the field boxes and the clearing
  const int cols = int(std::ceil(std::sqrt(double(field + 9))));
  const int goal_col = std::clamp(int(std::lround(options.goal_at * (cols - 1))), 1, std::max(1, cols - 2));
  const Vec2 goal(goal_col * s, goal_col * s);
  scene.start.position = Vec2(-1.5, -1.5);
  scene.start.heading = 0.0;
  scene.goal.position = goal;
  int placed = 0;
  for (int row = 0; placed < field; ++row) {
    for (int col = 0; col < cols && placed < field; ++col) {
      if (std::abs(col - goal_col) <= 1 && std::abs(row - goal_col) <= 1) continue;  // the clearing
      const Vec2 c(col * s + uniform(-0.1, 0.1), row * s + uniform(-0.1, 0.1));
      add("box_" + std::to_string(placed), c, uniform(0.3, 0.6), uniform(0.3, 0.6), uniform(-kPi / 2.0, kPi / 2.0));
      ++placed;
    }
  }
  for (std::size_t k = 0; k < ring.size() && int(k) < options.boxes; ++k) {
    add("ring_" + std::to_string(k), goal + ring[k].first, ring[k].second.x(), ring[k].second.y(), 0.0);
  }
  return scene;
}

}  // namespace imhap::test
