// libFuzzer target: SceneFromJson and, for scenes it accepts, SceneToJson read back again, which
// must succeed and give a scene of the same shape (a writer that rounds a value out of its range
// or writes a key the reader refuses aborts here); small scenes (12 obstacles) are then planned on the default
// body at 20 fps, so that odd geometry reaches the planner.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "imhap/io/scene_json.h"
#include "imhap/plan/planner.h"

// scenes with up to this many obstacles are planned (a walled-in goal is the planner's worst case:
// fuzz/corpus/scene_json/hostile-walled-in-small.json has 12 boxes round it)
constexpr std::size_t kMaxPlannedObstacles = 12;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto scene = imhap::SceneFromJson(text, "fuzz.json", ".");
  if (!scene) return 0;
  const std::string written = imhap::SceneToJson(*scene);
  // an empty folder keeps body paths as written
  auto again = imhap::SceneFromJson(written, "fuzz.json", "");
  if (!again) {
    std::fprintf(stderr, "SceneToJson wrote a scene SceneFromJson refuses: %s\n%s", again.error().message.c_str(),
                 written.c_str());
    std::abort();
  }
  if (again->obstacles.size() != scene->obstacles.size() || again->chairs.size() != scene->chairs.size() ||
      again->waypoints.size() != scene->waypoints.size() ||
      again->motion_settings.size() != scene->motion_settings.size() || again->body != scene->body ||
      again->inline_body.has_value() != scene->inline_body.has_value() ||
      again->start.seated_on != scene->start.seated_on || again->goal.sit_on != scene->goal.sit_on) {
    std::fprintf(stderr, "SceneToJson then SceneFromJson changed the scene's shape:\n%s", written.c_str());
    std::abort();
  }
  // small scenes (at most kMaxPlannedObstacles obstacles), within 20 m of the origin, are planned
  // (the plan may fail, but must not crash)
  const auto near = [](const imhap::Vec2& p) { return p.cwiseAbs().maxCoeff() <= 20.0; };
  bool small = scene->obstacles.size() <= kMaxPlannedObstacles && scene->chairs.size() <= 3 && scene->waypoints.size() <= 3 &&
               near(scene->start.position) && near(scene->goal.position) && scene->inline_body == std::nullopt &&
               scene->body == "adult-male";
  for (const imhap::Vec2& w : scene->waypoints) small = small && near(w);
  for (const imhap::Obstacle& o : scene->obstacles) small = small && o.box.center.cwiseAbs().maxCoeff() <= 20.0;
  for (const imhap::SceneChair& c : scene->chairs) small = small && near(c.position);
  if (small) {
    static const imhap::Skeleton skeleton = *imhap::BuildSkeleton(*imhap::MakePresetBody("adult-male"));
    scene->fps = 20.0;
    (void)imhap::PlanScene(*scene, skeleton);
  }
  return 0;
}
