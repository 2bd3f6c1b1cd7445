// Scene files (docs/scenes.md): the floor, boxes that block or hang overhead, chairs, where the
// character starts and where it should go, e.g.
//   {"body": "adult-male", "start": {"seated_on": "desk_chair"}, "goal": {"position": [6.0, 2.5]},
//    "obstacles": [{"name": "duct", "kind": "overhead", "center": [3, 1.35, 0], "size": [1.6, 0.1, 3]}],
//    "chairs": [{"name": "desk_chair", "position": [0, -0.35], "facing": 0}]}
#pragma once

#include <string>
#include <string_view>

#include "imhap/core/expected.h"
#include "imhap/scene/scene.h"

namespace imhap {

// Parses a scene file's text. `source` names the file in messages and becomes Scene::source and
// the start of every Obstacle::where and SceneChair::where ("office.json: obstacles[1] ('wall')").
// A body path is taken relative to `folder`. Headings, yaws and facings are degrees in the text
// and radians in the Scene. Fails (ErrorCode::kParse) on a syntax error, naming the line and
// column, or on a bad field, naming the field path, the value and what is allowed: unknown keys,
// wrong types or array lengths, numbers out of range, duplicate names, or a start or goal that
// names no chair.
Expected<Scene> SceneFromJson(std::string_view text, const std::string& source, const std::string& folder);

// Reads and parses a scene file; a body path is taken relative to the file's folder.
Expected<Scene> LoadSceneFile(const std::string& path);

// Writes a scene in the file format SceneFromJson reads: keys in a fixed order, every value
// written (defaults too), angles in degrees, numbers rounded to 1e-9. For a scene that
// SceneFromJson returned, SceneFromJson(SceneToJson(scene), ...) gives the same scene field for
// field, provided its numbers have at most 9 decimals. Body paths are written as the scene holds
// them (already joined to the folder), so read the text back with folder "." or the same absolute
// folder. An inline body is written as a body object: a preset of the same mass table, the
// stature, and the segment lengths and masses that differ from that preset (exactly, not rounded).
std::string SceneToJson(const Scene& scene);

}  // namespace imhap
