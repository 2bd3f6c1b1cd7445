#include "imhap/scene/random_scene.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace imhap {

Scene MakeRandomScene(const RandomSceneOptions& options, std::uint64_t seed) {
  // a portable generator and our own draws (std distributions differ between libraries)
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * (double(rng() >> 11) * 0x1.0p-53); };
  Scene scene;
  scene.source = "random scene " + std::to_string(seed);
  scene.body = options.body;
  scene.start.position = Vec2(0.0, 0.0);
  scene.start.heading = 0.0;
  scene.goal.position = Vec2(0.0, options.length);
  const double half = 0.5 * options.width;
  auto add = [&](const std::string& name, ObstacleKind kind, const Vec3& center, const Vec3& size, double yaw) {
    // lengths to 0.1 mm and yaws to 0.1 deg, so that the scene file (SceneToJson) holds it exactly
    const auto tenth_mm = [](double v) { return std::round(v * 1e4) / 1e4; };
    Obstacle o;
    o.name = name;
    o.kind = kind;
    o.box.center = center.unaryExpr(tenth_mm);
    o.box.size = size.unaryExpr(tenth_mm);
    o.box.yaw = DegreesToRadians(std::round(RadiansToDegrees(yaw) * 10.0) / 10.0);
    o.where = scene.source + ": " + name;
    scene.obstacles.push_back(o);
  };
  // a closed room: 1 m behind the start and beyond the goal
  const double wall_length = options.length + 2.4;
  add("left_wall", ObstacleKind::kBlocking, Vec3(half + 0.1, 1.25, 0.5 * options.length), Vec3(0.2, 2.5, wall_length), 0.0);
  add("right_wall", ObstacleKind::kBlocking, Vec3(-half - 0.1, 1.25, 0.5 * options.length), Vec3(0.2, 2.5, wall_length), 0.0);
  add("back_wall", ObstacleKind::kBlocking, Vec3(0.0, 1.25, -1.1), Vec3(options.width + 0.4, 2.5, 0.2), 0.0);
  add("front_wall", ObstacleKind::kBlocking, Vec3(0.0, 1.25, options.length + 1.1), Vec3(options.width + 0.4, 2.5, 0.2), 0.0);
  // boxes scattered over the room, each at least min_gap (by bounding circles) from the others, the
  // walls, the start and the goal, so that a way through always exists
  std::vector<std::pair<Vec2, double>> placed;  // centre and bounding radius
  for (int i = 0; i < options.blocking; ++i) {
    for (int attempt = 0; attempt < 400; ++attempt) {
      const double shrink = attempt < 200 ? 1.0 : 0.5;
      const double sx = shrink * uniform(0.2, 0.9), sz = shrink * uniform(0.2, 0.9), height = uniform(0.4, 1.5);
      const double yaw = uniform(-kPi / 2.0, kPi / 2.0);
      const double radius = 0.5 * std::hypot(sx, sz);
      const double limit = half - options.min_gap - radius;
      if (limit <= 0.0) continue;
      const Vec2 c(uniform(-limit, limit), uniform(0.0, options.length));
      const auto clear = [&](const Vec2& p, double r) { return (c - p).norm() >= radius + r + options.min_gap; };
      if (!clear(scene.start.position, 0.3) || !clear(scene.goal.position, 0.3)) continue;
      if (!std::all_of(placed.begin(), placed.end(), [&](const auto& o) { return clear(o.first, o.second); })) continue;
      placed.push_back({c, radius});
      add("box_" + std::to_string(i), ObstacleKind::kBlocking, Vec3(c.x(), 0.5 * height, c.y()), Vec3(sx, height, sz), yaw);
      break;
    }
  }
  for (int i = 0; i < options.overhead; ++i) {
    const double depth = uniform(0.1, 1.2), thickness = uniform(0.05, 0.4);
    const double underside = uniform(options.min_underside, options.max_underside);
    const double z = uniform(2.0, options.length - 2.0);
    add("overhead_" + std::to_string(i), ObstacleKind::kOverhead, Vec3(0.0, underside + 0.5 * thickness, z),
        Vec3(options.width + 0.4, thickness, depth), 0.0);
  }
  return scene;
}

}  // namespace imhap
