#include "imhap/io/rig.h"

#include <array>
#include <cmath>
#include <string>

#include "imhap/scene/collision.h"
#include "imhap/scene/scene.h"

namespace imhap {

int Rig::Find(std::string_view name) const {
  for (int i = 0; i < size(); ++i)
    if (joints[i].name == name) return i;
  return -1;
}

int Rig::FindHAnim(Joint joint) const {
  for (int i = 0; i < size(); ++i)
    if (joints[i].hanim == Index(joint)) return i;
  return -1;
}

Expected<RootMotion> ParseRootMotion(std::string_view text) {
  if (text == "hips") return RootMotion::kHips;
  if (text == "ground") return RootMotion::kGroundRoot;
  if (text == "in-place") return RootMotion::kInPlace;
  return MakeError(ErrorCode::kInvalidArgument, "root motion: unknown value '" + std::string(text) + "' (choices: hips, ground, in-place)");
}

std::string_view RootMotionName(RootMotion root_motion) {
  switch (root_motion) {
    case RootMotion::kHips: return "hips";
    case RootMotion::kGroundRoot: return "ground";
    case RootMotion::kInPlace: return "in-place";
  }
  return "hips";
}

RigFrame RestFrame(const Rig& rig) {
  RigFrame frame;
  frame.translations.reserve(rig.joints.size());
  frame.rotations.reserve(rig.joints.size());
  for (const RigJoint& joint : rig.joints) {
    frame.translations.push_back(joint.rest_translation);
    frame.rotations.push_back(joint.rest_rotation);
  }
  return frame;
}

RigWorld RigWorldTransforms(const Rig& rig, const RigFrame& frame) {
  RigWorld world;
  const int n = rig.size();
  world.positions.resize(n);
  world.orientations.resize(n);
  for (int i = 0; i < n; ++i) {
    const int parent = rig.joints[i].parent;
    if (parent < 0) {
      world.positions[i] = frame.translations[i];
      world.orientations[i] = frame.rotations[i];
    } else {
      world.positions[i] = world.positions[parent] + world.orientations[parent] * frame.translations[i];
      world.orientations[i] = (world.orientations[parent] * frame.rotations[i]).normalized();
    }
  }
  return world;
}

namespace {

// The heading (rad about +Y) a world orientation faces: its +Z axis on the ground.
double HeadingOf(const Quat& orientation) {
  const Vec3 forward = orientation * Vec3::UnitZ();
  if (std::hypot(forward.x(), forward.z()) < 1e-9) return 0.0;
  return std::atan2(forward.x(), forward.z());
}

struct EndSite {
  Site site;
  std::string_view name;
};
constexpr std::array<EndSite, 5> kEndSites = {{{Site::kLToeTip, "l_toe_tip"},
                                               {Site::kRToeTip, "r_toe_tip"},
                                               {Site::kLHandTip, "l_hand_tip"},
                                               {Site::kRHandTip, "r_hand_tip"},
                                               {Site::kSkullTip, "skull_tip"}}};

}  // namespace

Export MakeExport(const Clip& clip, const ExportOptions& options) {
  const Skeleton& sk = clip.skeleton;
  Export out;
  out.fps = clip.fps;
  out.root_motion = options.root_motion;
  out.generator = "imhap 0.1.0";
  out.stature = sk.stature;
  out.rig.name = sk.name;

  const bool ground = options.root_motion == RootMotion::kGroundRoot;
  const int first = ground ? 1 : 0;  // rig index of humanoid_root
  if (ground) out.rig.joints.push_back({"root", -1, Vec3::Zero(), Quat::Identity(), false, -1});
  for (int j = 0; j < kJointCount; ++j) {
    RigJoint joint;
    joint.name = std::string(kJointNames[j]);
    joint.parent = kJointParents[j] < 0 ? (ground ? 0 : -1) : kJointParents[j] + first;
    joint.rest_translation = j == 0 ? sk.root_rest_position : sk.offsets[j];
    joint.hanim = j;
    out.rig.joints.push_back(joint);
  }
  if (ground) {
    out.rig.joints[first].rest_translation = sk.root_rest_position;  // the root bone is at the origin
  }
  if (options.end_sites) {
    for (const EndSite& end : kEndSites) {
      RigJoint joint;
      joint.name = std::string(end.name);
      joint.parent = Index(kSiteJoints[Index(end.site)]) + first;
      joint.rest_translation = sk.site_offsets[Index(end.site)];
      joint.end_site = true;
      out.rig.joints.push_back(joint);
    }
  }

  const RigFrame rest = RestFrame(out.rig);
  out.frames.reserve(clip.frames.size());
  out.com.reserve(clip.frames.size());
  for (const ClipFrame& frame : clip.frames) {
    RigFrame f = rest;
    for (int j = 0; j < kJointCount; ++j) f.rotations[j + first] = frame.pose.rotations[j];
    Vec3 root = frame.pose.root_translation;
    switch (options.root_motion) {
      case RootMotion::kHips:
        f.translations[first] = root;
        break;
      case RootMotion::kInPlace:
        f.translations[first] = Vec3(0.0, root.y(), 0.0);
        break;
      case RootMotion::kGroundRoot: {
        const Quat yaw = YawRotation(HeadingOf(frame.pose.rotations[0]));
        f.translations[0] = Vec3(root.x(), 0.0, root.z());
        f.rotations[0] = yaw;
        f.translations[first] = Vec3(0.0, root.y(), 0.0);
        f.rotations[first] = (yaw.conjugate() * frame.pose.rotations[0]).normalized();
        break;
      }
    }
    out.frames.push_back(std::move(f));
    out.com.push_back(frame.com);
  }

  for (int s = 0; s < kSiteCount; ++s) {
    const Site site = static_cast<Site>(s);
    if (site != Site::kLHeel && site != Site::kRHeel && site != Site::kLToeTip && site != Site::kRToeTip) continue;
    FlagTrack track;
    track.name = std::string(kSiteNames[s]);
    track.values.reserve(clip.frames.size());
    for (const ClipFrame& frame : clip.frames) track.values.push_back(HasContact(frame, site) ? 1 : 0);
    out.contacts.push_back(std::move(track));
  }
  for (const Keyframe& key : clip.keyframes) {
    const std::string motion =
        key.motion >= 0 && key.motion < int(clip.motions.size()) ? clip.motions[key.motion].motion : "";
    out.keyframes.push_back({key.frame, key.name, motion});
  }
  for (const MotionRecord& motion : clip.motions)
    out.motions.push_back({motion.motion, motion.first_frame, motion.last_frame});

  if (options.shapes) {
    // the capsule model, posed at rest: rest frames are parallel to the world, so an end's
    // position in its joint's frame is its rest world position minus the joint's
    const CapsuleModel model = MakeCapsuleModel(sk);
    ModelPose rest_model;
    ForwardKinematics(sk, Pose::Rest(sk), &rest_model);
    std::vector<Capsule> capsules(model.size());
    PoseCapsules(model, rest_model, capsules);
    for (int i = 0; i < model.size(); ++i) {
      const int j = Index(model.segments[i].joint);
      const Vec3& origin = rest_model.joint_positions[j];
      out.shapes.push_back({j + first, std::string(model.segments[i].segment), capsules[i].a - origin,
                            capsules[i].b - origin, capsules[i].radius});
    }
  }
  return out;
}

}  // namespace imhap

namespace imhap {

ExportMesh BoxMesh(const std::string& name, const Vec3& center, const Vec3& size, const Quat& rotation, const Vec3& color) {
  ExportMesh mesh;
  mesh.name = name;
  mesh.color = color;
  const Vec3 half = 0.5 * size;
  // each face: its normal axis and sign; four corners counter-clockwise seen from outside
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {1, -1}) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Vec3 n = Vec3::Zero();
      n[axis] = sign;
      const int first = int(mesh.positions.size());
      for (auto [a, b] : {std::pair{-1, -1}, std::pair{1, -1}, std::pair{1, 1}, std::pair{-1, 1}}) {
        Vec3 p = n.cwiseProduct(half);
        p[u] = a * half[u];
        p[v] = sign * b * half[v];
        mesh.positions.push_back(center + rotation * p);
      }
      mesh.triangles.push_back({first, first + 1, first + 2});
      mesh.triangles.push_back({first, first + 2, first + 3});
    }
  }
  return mesh;
}

std::vector<ExportMesh> SceneMeshes(const Clip& clip, const Scene* scene) {
  const Vec3 chair_color(0.55, 0.38, 0.25), blocking_color(0.62, 0.62, 0.6), overhead_color(0.45, 0.55, 0.7);
  auto yaw = [](double angle) { return Quat(Eigen::AngleAxisd(angle, Vec3::UnitY())); };
  std::vector<ExportMesh> meshes;
  if (scene) {
    for (const Obstacle& obstacle : scene->obstacles) {
      meshes.push_back(BoxMesh(obstacle.name.empty() ? "obstacle_" + std::to_string(meshes.size() + 1) : obstacle.name,
                               obstacle.box.center, obstacle.box.size, yaw(obstacle.box.yaw),
                               obstacle.kind == ObstacleKind::kOverhead ? overhead_color : blocking_color));
    }
    for (const SceneChair& chair : scene->chairs) {
      const Box seat = chair.seat_box(), back = chair.back_box();
      meshes.push_back(BoxMesh(chair.name + "_seat", seat.center, seat.size, yaw(seat.yaw), chair_color));
      if (back.size.y() > 0.0) meshes.push_back(BoxMesh(chair.name + "_back", back.center, back.size, yaw(back.yaw), chair_color));
    }
    return meshes;
  }
  for (std::size_t i = 0; i < clip.chairs.size(); ++i) {
    const Chair& chair = clip.chairs[i];
    const double height = chair.seat_front.y();
    if (!(height > 0.0)) continue;
    const Vec3 forward(std::sin(chair.facing), 0.0, std::cos(chair.facing));
    const Vec3 centre = Vec3(chair.seat_front.x(), 0.5 * height, chair.seat_front.z()) - 0.5 * chair.depth * forward;
    meshes.push_back(BoxMesh(i == 0 ? std::string("chair_seat") : "chair_" + std::to_string(i + 1) + "_seat", centre,
                             Vec3(chair.width, height, chair.depth), yaw(chair.facing), chair_color));
  }
  return meshes;
}

void RotateExport(Export* ex, const Quat& rotation) {
  const Quat r = rotation.normalized();
  for (int j = 0; j < ex->rig.size(); ++j) {
    RigJoint& joint = ex->rig.joints[j];
    if (joint.parent >= 0) continue;
    joint.rest_translation = r * joint.rest_translation;
    joint.rest_rotation = (r * joint.rest_rotation).normalized();
    for (RigFrame& frame : ex->frames) {
      frame.translations[j] = r * frame.translations[j];
      frame.rotations[j] = (r * frame.rotations[j]).normalized();
    }
  }
  for (ExportMesh& mesh : ex->meshes)
    for (Vec3& p : mesh.positions) p = r * p;
  for (Vec3& c : ex->com) c = r * c;
}

}  // namespace imhap
