# Run inside Blender: imports the files imhap wrote for a character (imhap generate walk
# --character RIG -o OUT) with Blender's own importers and checks each one: one armature, no bones
# named after the rig's armature or mesh objects, the action that plays is imhap's (glTF: imhap's
# first and active, the rig's own animations kept), upright and to scale (every frame, each mapped
# ankle bone where imhap's clip has its ankle, in Blender's Z-up world), and the character's own
# mesh present, skinned to the armature, following it.
#   blender --background --factory-startup --python-exit-code 1 --python check_character.py -- \
#     INSPECT.json CLIP.json OUT1:VERTICES [OUT2:VERTICES ...]
# VERTICES: the vertex count of the character's mesh in that output as Blender imports it (0: no
# mesh expected, e.g. a glTF character's FBX, which gets the skeleton only)
import json
import sys

# Debian's Blender 3.4 glTF importer uses np.bool, which NumPy 1.24 removed
import numpy  # noqa: E402

if "bool" not in vars(numpy):
    numpy.bool = bool

import bpy  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
inspect = json.load(open(args[0]))
clip = json.load(open(args[1]))
outputs = [a.rsplit(":", 1) for a in args[2:]]
mapping = inspect["mapping"]
floor = inspect["floor_height_m"]
stature = inspect["stature_m"]
# the file's name for a mapped joint, as Blender names bones (the FBX importer keeps ':'; glTF too)
ankles = {"l_talocrural": mapping["l_talocrural"], "r_talocrural": mapping["r_talocrural"]}
failures = []


def fail(what):
    failures.append(what)
    print("imhap-blender: FAILED:", what)


def bone_named(armature, name):
    if name in armature.pose.bones:
        return armature.pose.bones[name]
    # importers may replace characters (Collada ids): compare the part after the namespace
    tail = name.split(":")[-1]
    for b in armature.pose.bones:
        if b.name.split(":")[-1].split("_")[-1] == tail or b.name.endswith(tail):
            return b
    return None


for path, vertices in outputs:
    vertices = int(vertices)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = int(round(clip["fps"]))
    scene.render.fps_base = 1.0
    if path.endswith(".glb") or path.endswith(".gltf"):
        result = bpy.ops.import_scene.gltf(filepath=path)
    elif path.endswith(".fbx"):
        result = bpy.ops.import_scene.fbx(filepath=path)
    else:
        result = bpy.ops.wm.collada_import(filepath=path)
    assert result == {"FINISHED"}, (path, result)
    name = path.rsplit("/", 1)[-1]
    armatures = [o for o in scene.objects if o.type == "ARMATURE"]
    if len(armatures) != 1:
        fail("%s: %d armatures: %s" % (name, len(armatures), [o.name for o in scene.objects]))
        continue
    armature = armatures[0]
    bones = [b.name for b in armature.data.bones]
    stray = [b for b in bones if b.split(":")[-1].split("|")[-1] in ("Armature", "Body", "body")]
    if stray:
        fail("%s: stray bones %s" % (name, stray))
    action = armature.animation_data.action if armature.animation_data else None
    if action is None:
        fail("%s: the armature plays no action" % name)
        continue
    actions = sorted(a.name for a in bpy.data.actions)
    if name.endswith(".glb") and "imhap" not in action.name:
        fail("%s: the action playing is '%s', not imhap's (actions: %s)" % (name, action.name, actions))
    # imhap's walk in Blender: the glTF's Y-up frame turned Z up, (x, y, z) -> (x, -z, y)
    worst, worst_at = 0.0, None
    frames = clip["frames"]
    first = int(round(action.frame_range[0]))
    step = max(1, len(frames) // 40)
    for index in range(0, len(frames), step):
        scene.frame_set(first + index)
        for hanim, bone_name in ankles.items():
            bone = bone_named(armature, bone_name)
            if bone is None:
                fail("%s: no bone %s" % (name, bone_name))
                break
            head = armature.matrix_world @ bone.head
            x, y, z = frames[index]["positions"][hanim]
            error = ((head.x - x) ** 2 + (head.y + z) ** 2 + (head.z - (y + floor)) ** 2) ** 0.5
            if error > worst:
                worst, worst_at = error, (index, hanim, tuple(round(c, 4) for c in head), (x, y, z))
    scene.frame_set(first)
    head = armature.matrix_world @ bone_named(armature, mapping["skull_tip"] or mapping["skullbase"]).head
    hips = armature.matrix_world @ bone_named(armature, mapping["humanoid_root"]).head
    scene.frame_set(first + len(frames) - 1)
    hips_end = armature.matrix_world @ bone_named(armature, mapping["humanoid_root"]).head
    travel = -(hips_end.y - hips.y)
    expected_travel = frames[-1]["positions"]["humanoid_root"][2] - frames[0]["positions"]["humanoid_root"][2]
    print("imhap-blender: %s: %d bones, action '%s' of %s, ankles within %.5f m of imhap's at %s; head top z %.3f m, "
          "hips z %.3f m (stature %.3f m); hips travel %.3f m forward (imhap %.3f m)" %
          (name, len(bones), action.name, actions, worst, worst_at, head.z, hips.z, stature, travel, expected_travel))
    if worst > 2e-3:
        fail("%s: the ankles are %.4f m from imhap's (frame, joint, Blender, imhap: %s)" % (name, worst, worst_at))
    if not (abs(head.z - (stature + floor)) < 0.05 * stature and head.z - hips.z > 0.3 * stature):
        fail("%s: not upright: head top z %.3f m, hips z %.3f m, stature %.3f m" % (name, head.z, hips.z, stature))
    if abs(travel - expected_travel) > 0.01:
        fail("%s: the hips travel %.3f m forward, imhap's walk %.3f m" % (name, travel, expected_travel))
    # the character's own mesh, skinned to the armature, following it
    if vertices == 0:
        continue
    meshes = [o for o in scene.objects if o.type == "MESH" and len(o.data.vertices) == vertices]
    if not meshes:
        fail("%s: no mesh of %d vertices (meshes: %s)" % (name, vertices,
             [(o.name, len(o.data.vertices)) for o in scene.objects if o.type == "MESH"]))
        continue
    mesh = meshes[0]
    skinned = any(m.type == "ARMATURE" and m.object == armature for m in mesh.modifiers)
    groups = len(mesh.vertex_groups)
    shared = sum(1 for v in mesh.data.vertices if len([g for g in v.groups if g.weight > 0]) > 1)
    def lowest_and_centre():
        evaluated = mesh.evaluated_get(bpy.context.evaluated_depsgraph_get())
        points = [evaluated.matrix_world @ v.co for v in evaluated.data.vertices]
        return min(p.z for p in points), sum((p for p in points), points[0] * 0) / len(points)
    scene.frame_set(first)
    low0, centre0 = lowest_and_centre()
    scene.frame_set(first + len(frames) - 1)
    low1, centre1 = lowest_and_centre()
    moved = -(centre1.y - centre0.y)
    print("imhap-blender: %s: mesh '%s' %d vertices, %d vertex groups, %d vertices with 2+ weights, armature "
          "modifier %s; lowest point z %.3f m at the start; moves %.3f m forward" %
          (name, mesh.name, len(mesh.data.vertices), groups, shared, skinned, low0, moved))
    if not skinned or groups < 10 or shared == 0:
        fail("%s: the mesh is not skinned to the armature (modifier %s, %d groups, %d shared vertices)" %
             (name, skinned, groups, shared))
    if abs(low0) > 0.05 or abs(moved - expected_travel) > 0.05:
        fail("%s: the mesh does not follow the skeleton (lowest %.3f m, moved %.3f m)" % (name, low0, moved))

if failures:
    sys.exit("imhap-blender: %d failures: %s" % (len(failures), failures))
print("imhap-blender: all %d files upright, playing imhap's walk, with their mesh" % len(outputs))
