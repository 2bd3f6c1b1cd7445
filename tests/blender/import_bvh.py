# Run inside Blender: imports an imhap BVH with Blender's own importer and compares every
# joint's position, every frame, with the JSON clip of the same motion.
#   blender --background --factory-startup --python-exit-code 1 --python import_bvh.py -- CLIP.bvh CLIP.json
import builtins
import json
import sys

# Debian's Blender 3.4 BVH importer opens files with mode 'rU', which Python 3.11 rejects
_open = builtins.open
def _open_without_u(file, mode="r", *args, **kwargs):
    return _open(file, mode.replace("U", ""), *args, **kwargs)
builtins.open = _open_without_u

import bpy  # noqa: E402

bvh_path, json_path, scale = sys.argv[sys.argv.index("--") + 1:][:3]
clip = json.load(open(json_path))
joints = [j["name"] for j in clip["skeleton"]["joints"]]

bpy.ops.wm.read_factory_settings(use_empty=True)
# scale 0.01 takes centimetres to metres; the BVH is Y-up with the character facing +Z (the
# importer's defaults for the axes)
result = bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=float(scale), axis_forward="-Z", axis_up="Y",
                                 frame_start=1, use_fps_scale=False, update_scene_fps=True,
                                 update_scene_duration=True, rotate_mode="NATIVE")
assert result == {"FINISHED"}, result
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
scene = bpy.context.scene
assert abs(scene.render.fps / scene.render.fps_base - clip["fps"]) < 1e-3, (scene.render.fps, scene.render.fps_base, clip["fps"])

worst = 0.0
worst_at = None
for index, frame in enumerate(clip["frames"]):
    scene.frame_set(index + 1)
    for name in joints:
        head = armature.matrix_world @ armature.pose.bones[name].head
        x, y, z = frame["positions"][name]
        # Blender is Z-up: BVH (x, y, z) is Blender (x, -z, y)
        error = ((head.x - x) ** 2 + (head.y + z) ** 2 + (head.z - y) ** 2) ** 0.5
        if error > worst:
            worst, worst_at = error, (index, name)

# upright and to scale: where the character stands tallest, the skull top (the End Site of
# skullbase) is the stature above Blender's floor, and the heels are on it
tallest = max(range(len(clip["frames"])), key=lambda i: clip["frames"][i]["positions"]["skull_tip"][1])
scene.frame_set(tallest + 1)
skull = armature.matrix_world @ armature.pose.bones["skullbase"].tail
ankle = armature.matrix_world @ armature.pose.bones["l_talocrural"].head
stature = clip["skeleton"]["stature"]
print("imhap-blender: frames %d, worst joint error %.6f m at %s; standing at frame %d: skull top z %.4f m "
      "(stature %.4f m), ankle z %.4f m" % (len(clip["frames"]), worst, worst_at, tallest + 1, skull.z, stature, ankle.z))
# feet planted: while a foot is flat on the floor (heel and toe tip in contact, in the JSON clip)
# its ankle stays where it is in Blender, within 1 mm
slide = 0.0
for side in ("l", "r"):
    previous = None
    for index, frame in enumerate(clip["frames"]):
        flat = side + "_heel" in frame["contacts"] and side + "_toe_tip" in frame["contacts"]
        if not flat:
            previous = None
            continue
        scene.frame_set(index + 1)
        ankle_now = (armature.matrix_world @ armature.pose.bones[side + "_talocrural"].head).copy()
        if previous is not None:
            slide = max(slide, (ankle_now - previous).length)
        previous = ankle_now
print("imhap-blender: planted feet slide at most %.6f m" % slide)
if slide > 1e-3:
    sys.exit("planted feet slide %.6f m" % slide)
if worst > 1e-3:
    sys.exit("joint positions differ by %.6f m at %s" % (worst, worst_at))
# (a walk's hips pass a little above their standing height, over the heel, so the tallest frame
# is compared with the clip's own skull top, which must be about the stature in a clip that
# stands at all; a crouch walk never does)
expected = clip["frames"][tallest]["positions"]["skull_tip"][1]
stands = any(f["contacts"] and f["positions"]["skull_tip"][1] > stature - 0.01 for f in clip["frames"])
if abs(skull.z - expected) > 1e-3 or (stands and abs(expected - stature) > 0.01):
    sys.exit("not upright and to scale: the skull top is at %.4f m, the clip has %.4f m, the stature is %.4f m" %
             (skull.z, expected, stature))
