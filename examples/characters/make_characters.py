# Makes the sample characters in this folder with Blender (3.4), reproducibly:
#   blender --background --factory-startup --python-exit-code 1 --python make_characters.py -- OUTDIR
# A Mixamo-named armature (Blender's Z up, facing -Y, T-pose, 1.70 m to the top of the head) with
# a low-poly skinned body (one box per bone; the vertices at each box's upper end are shared with
# the parent bone, 75/25), exported by Blender's own exporters:
#   mychar.glb  glTF 2.0 binary, with an animation of its own ("Idle", 24 frames: the arms sink)
#   mychar.fbx  binary FBX (Blender's defaults: Y up as FBX states it, leaf bones added)
#   mychar.dae  Collada 1.4 (Blender's defaults: Z_UP, the armature and the mesh as nodes)
#   mychar.bvh  the skeleton alone (Blender's BVH exporter, one frame of the rest pose; Blender writes
#               it in its own axes, Z up, as a Z-up BVH from another tool would be)
# and mychar.x3d, an X3D H-Anim humanoid with the same joint centres (written here: Blender has no
# H-Anim exporter). Made by the imhap authors; CC0.
import math
import os
import sys

import bpy
from mathutils import Vector

out = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else os.path.dirname(os.path.abspath(__file__))
os.makedirs(out, exist_ok=True)
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = 24
scene.frame_start, scene.frame_end = 1, 24

P = "mixamorig:"
# name, parent, head, tail, half width of its box (m); Blender's frame: +X the character's left
bones = [
    ("Hips", None, (0, 0, 0.95), (0, 0, 1.05), 0.15),
    ("Spine", "Hips", (0, 0, 1.05), (0, 0, 1.17), 0.14),
    ("Spine1", "Spine", (0, 0, 1.17), (0, 0, 1.29), 0.14),
    ("Spine2", "Spine1", (0, 0, 1.29), (0, 0, 1.41), 0.15),
    ("Neck", "Spine2", (0, 0, 1.41), (0, -0.01, 1.52), 0.05),
    ("Head", "Neck", (0, -0.01, 1.52), (0, -0.01, 1.70), 0.09),
    ("HeadTop_End", "Head", (0, -0.01, 1.70), (0, -0.01, 1.76), 0.0),
]
for side, s in (("Left", 1), ("Right", -1)):
    bones += [
        (side + "UpLeg", "Hips", (s * 0.09, 0, 0.93), (s * 0.09, -0.01, 0.50), 0.07),
        (side + "Leg", side + "UpLeg", (s * 0.09, -0.01, 0.50), (s * 0.09, 0.02, 0.08), 0.05),
        (side + "Foot", side + "Leg", (s * 0.09, 0.02, 0.08), (s * 0.09, -0.11, 0.02), 0.04),
        (side + "ToeBase", side + "Foot", (s * 0.09, -0.11, 0.02), (s * 0.09, -0.17, 0.02), 0.035),
        (side + "Toe_End", side + "ToeBase", (s * 0.09, -0.17, 0.02), (s * 0.09, -0.20, 0.02), 0.0),
        (side + "Shoulder", "Spine2", (s * 0.03, 0, 1.40), (s * 0.17, 0, 1.40), 0.05),
        (side + "Arm", side + "Shoulder", (s * 0.17, 0, 1.40), (s * 0.45, 0, 1.40), 0.045),
        (side + "ForeArm", side + "Arm", (s * 0.45, 0, 1.40), (s * 0.70, 0, 1.40), 0.04),
        (side + "Hand", side + "ForeArm", (s * 0.70, 0, 1.40), (s * 0.79, 0, 1.40), 0.035),
        (side + "HandMiddle1", side + "Hand", (s * 0.79, 0, 1.40), (s * 0.84, 0, 1.40), 0.0),
    ]

arm_data = bpy.data.armatures.new("Armature")
armature = bpy.data.objects.new("Armature", arm_data)
scene.collection.objects.link(armature)
bpy.context.view_layer.objects.active = armature
bpy.ops.object.mode_set(mode="EDIT")
for name, parent, head, tail, _ in bones:
    b = arm_data.edit_bones.new(P + name)
    b.head, b.tail = head, tail
    b.roll = 0.0
    if parent:
        b.parent = arm_data.edit_bones[P + parent]
bpy.ops.object.mode_set(mode="OBJECT")

# the body: a box round each bone that has a width
verts, faces, groups = [], [], []  # groups: per vertex [(bone, weight)]
for name, parent, head, tail, half in bones:
    if half <= 0:
        continue
    h, t = Vector(head), Vector(tail)
    axis = (t - h).normalized()
    u = axis.cross(Vector((0, 0, 1)) if abs(axis.z) < 0.9 else Vector((1, 0, 0))).normalized()
    v = axis.cross(u)
    first = len(verts)
    for end, point in ((0, h), (1, t)):
        for du, dv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            verts.append(point + half * (du * u + dv * v))
            if end == 0 and parent and parent != "Hips":
                groups.append([(name, 0.75), (parent, 0.25)])
            else:
                groups.append([(name, 1.0)])
    q = lambda *k: tuple(first + i for i in k)
    faces += [q(0, 3, 2, 1), q(4, 5, 6, 7), q(0, 1, 5, 4), q(1, 2, 6, 5), q(2, 3, 7, 6), q(3, 0, 4, 7)]
mesh = bpy.data.meshes.new("Body")
mesh.from_pydata([tuple(p) for p in verts], [], faces)
mesh.update()
body = bpy.data.objects.new("Body", mesh)
scene.collection.objects.link(body)
for name, *_ in bones:
    body.vertex_groups.new(name=P + name)
for i, influences in enumerate(groups):
    for name, weight in influences:
        body.vertex_groups[P + name].add([i], weight, "REPLACE")
body.parent = armature
modifier = body.modifiers.new("Armature", "ARMATURE")
modifier.object = armature

def select_only(*objects):
    bpy.ops.object.select_all(action="DESELECT")
    for o in objects:
        o.select_set(True)
    bpy.context.view_layer.objects.active = objects[0]

select_only(armature, body)
bpy.ops.export_scene.fbx(filepath=os.path.join(out, "mychar.fbx"), use_selection=True, bake_anim=False)
bpy.ops.wm.collada_export(filepath=os.path.join(out, "mychar.dae"), selected=True, include_animations=False)
select_only(armature)
bpy.ops.export_anim.bvh(filepath=os.path.join(out, "mychar.bvh"), frame_start=1, frame_end=1)

# its own animation, for the glTF: the arms sink from the T-pose over a second
action = bpy.data.actions.new("Idle")
armature.animation_data_create()
armature.animation_data.action = action
for side, s in (("Left", 1), ("Right", -1)):
    pb = armature.pose.bones[P + side + "Arm"]
    pb.rotation_mode = "XYZ"
    for frame, angle in ((1, 0.0), (24, s * -30.0)):
        pb.rotation_euler = (0.0, 0.0, math.radians(angle))
        pb.keyframe_insert("rotation_euler", frame=frame)
scene.frame_set(1)
select_only(armature, body)
bpy.ops.export_scene.gltf(filepath=os.path.join(out, "mychar.glb"), export_format="GLB", use_selection=True,
                          export_animations=True)

# X3D H-Anim: the same joint centres in X3D's Y-up frame (Blender (x, y, z) is X3D (x, z, -y))
hanim = [("humanoid_root", "Hips", None), ("sacroiliac", "Hips", "humanoid_root"), ("vl5", "Spine", "sacroiliac"),
         ("skullbase", "Head", "vl5")]
for s, side in (("l", "Left"), ("r", "Right")):
    hanim += [(s + "_hip", side + "UpLeg", "sacroiliac"), (s + "_knee", side + "Leg", s + "_hip"),
              (s + "_talocrural", side + "Foot", s + "_knee"), (s + "_metatarsophalangeal", side + "ToeBase", s + "_talocrural"),
              (s + "_shoulder", side + "Arm", "vl5"), (s + "_elbow", side + "ForeArm", s + "_shoulder"),
              (s + "_radiocarpal", side + "Hand", s + "_elbow")]
sites = [("skull_tip", "HeadTop_End", "skullbase"), ("l_toe_tip", "LeftToe_End", "l_metatarsophalangeal"),
         ("r_toe_tip", "RightToe_End", "r_metatarsophalangeal"), ("l_hand_tip", "LeftHandMiddle1", "l_radiocarpal"),
         ("r_hand_tip", "RightHandMiddle1", "r_radiocarpal")]
heads = {name: head for name, _, head, _, _ in bones}
def centre(bone):
    x, y, z = heads[bone]
    return "%.4f %.4f %.4f" % (x + 0.0, z + 0.0, -y + 0.0)
children = {}
for name, bone, parent in hanim + sites:
    children.setdefault(parent, []).append(name)
kind = {name: ("HAnimSite" if any(name == s[0] for s in sites) else "HAnimJoint") for name, _, _ in hanim + sites}
bone_of = {name: bone for name, bone, _ in hanim + sites}
lines = []
def emit(name, depth, field):
    pad = "  " * depth
    if kind[name] == "HAnimSite":
        lines.append('%s<HAnimSite DEF="hanim_%s" name="%s" translation="%s" containerField="%s"/>' %
                     (pad, name, name, centre(bone_of[name]), field))
        return
    lines.append('%s<HAnimJoint DEF="hanim_%s" name="%s" center="%s" containerField="%s">' %
                 (pad, name, name, centre(bone_of[name]), field))
    for child in children.get(name, []):
        emit(child, depth + 1, "children")
    lines.append("%s</HAnimJoint>" % pad)
emit("humanoid_root", 4, "skeleton")
with open(os.path.join(out, "mychar.x3d"), "w") as f:
    f.write('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<X3D profile="Immersive" version="3.3">\n'
            '  <head>\n    <component name="HAnim" level="1"/>\n'
            '    <meta name="generator" content="imhap examples/characters/make_characters.py"/>\n'
            '    <meta name="license" content="CC0-1.0"/>\n  </head>\n'
            '  <Scene>\n    <HAnimHumanoid DEF="hanim_humanoid" name="mychar" version="2.0">\n')
    f.write("\n".join(lines) + "\n")
    for name, _, _ in hanim:
        f.write('      <HAnimJoint USE="hanim_%s" containerField="joints"/>\n' % name)
    for name, _, _ in sites:
        f.write('      <HAnimSite USE="hanim_%s" containerField="sites"/>\n' % name)
    f.write("    </HAnimHumanoid>\n  </Scene>\n</X3D>\n")
print("imhap-characters: wrote", sorted(os.listdir(out)))
