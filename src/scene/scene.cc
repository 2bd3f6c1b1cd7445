#include "imhap/scene/scene.h"

namespace imhap {

Vec2 SceneChair::front_edge() const { return position + 0.5 * seat_depth * HeadingDirection(facing); }

Box SceneChair::seat_box() const {
  Box box;
  box.center = GroundToWorld(position, 0.5 * seat_height);
  box.size = Vec3(seat_width, seat_height, seat_depth);
  box.yaw = facing;
  return box;
}

Box SceneChair::back_box() const {
  constexpr double kThickness = 0.05;
  Box box;
  const Vec2 rear = position - (0.5 * seat_depth - 0.5 * kThickness) * HeadingDirection(facing);
  box.center = GroundToWorld(rear, seat_height + 0.5 * back_height);
  box.size = Vec3(seat_width, back_height, kThickness);
  box.yaw = facing;
  return box;
}

const SceneChair* Scene::FindChair(const std::string& name) const {
  for (const SceneChair& chair : chairs) {
    if (chair.name == name) return &chair;
  }
  return nullptr;
}

}  // namespace imhap
