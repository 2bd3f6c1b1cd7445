#!/usr/bin/env python3
"""Writes the hostile inputs of issue 12 (items 9, 12) as fuzz seeds, one folder per target.

    fuzz/hostile.py fuzz/corpus            # the committed seeds: every file under 200 KB
    fuzz/hostile.py build-fuzz/seeds --large   # CI: full-size seeds (each at most 9 MB) that
                                               # cross every limit of include/imhap/io/limits.h

The small seeds have the hostile shapes (deep nesting, an object of many keys, one interpolator
shared by many ROUTEs, many glTF buffers naming one BIN chunk, a large FBX template, a BVH without
channels claiming many frames); the large ones are over the limits themselves, so that the fuzzer
starts from inputs the readers refuse and mutates them around the limit checks. Deterministic.
"""
import os
import struct
import sys

SMALL = 200 * 1024


def deep(depth, opener="[", closer="]"):
    return opener * depth + closer * depth


def many_keys(n):
    return "{" + ",".join('"k%d":0' % i for i in range(n)) + "}"


def walled_in_scene(boxes):
    """the goal inside a ring of blocking boxes (the planner's worst case: no way in)"""
    import math
    obstacles = []
    for i in range(boxes):
        a = 2 * math.pi * i / boxes
        obstacles.append('{"name": "b%d", "kind": "blocking", "center": [%.4f, 1.0, %.4f], "size": [%.4f, 2.0, 0.2], '
                         '"yaw": %.4f}' % (i, 4 + 1.5 * math.cos(a), 1.5 * math.sin(a), 3 * math.pi * 1.6 / boxes + 0.05,
                                           math.degrees(a) + 90))
    return ('{"body": "adult-male", "fps": 20, "start": {"position": [0, 0]}, "goal": {"position": [4, 0]},\n'
            ' "obstacles": [\n  ' + ",\n  ".join(obstacles) + "\n ]}\n")


def bvh_no_channels(frames):
    head = ("HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n End Site\n {\n  OFFSET 0 10 0\n }\n}\nMOTION\n"
            "Frames: %d\nFrame Time: 0.01\n" % frames)
    return head + "\n" * frames


def bvh_many_joints(joints):
    out = ["HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"]
    for j in range(joints):
        out.append(" JOINT j%d\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n }\n" % j)
    out.append("}\nMOTION\nFrames: 1\nFrame Time: 0.01\n")
    out.append(" ".join(["0"] * (6 + 3 * joints)) + "\n")
    return "".join(out)


def x3d_shared(joints, keys, routes_per_joint=1):
    x = ["<X3D profile='Immersive' version='4.0'>\n<Scene>\n<HAnimHumanoid DEF='h' name='h' version='2.0'>\n"
         "<HAnimJoint DEF='r' name='humanoid_root' center='0 1 0' containerField='skeleton'>\n"]
    for j in range(joints):
        x.append("<HAnimJoint DEF='j%d' name='j%d'/>\n" % (j, j))
    x.append("</HAnimJoint>\n</HAnimHumanoid>\n<TimeSensor DEF='t' cycleInterval='1'/>\n")
    x.append("<OrientationInterpolator DEF='i' key='")
    x.append(" ".join("%.6f" % (k / (keys - 1)) for k in range(keys)))
    x.append("' keyValue='" + " ".join(["1 0 0 0"] * (keys - 1) + ["1 0 0 1.5"]) + "'/>\n")
    x.append("<ROUTE fromNode='t' fromField='fraction_changed' toNode='i' toField='set_fraction'/>\n")
    for j in range(joints):
        for _ in range(routes_per_joint):
            x.append("<ROUTE fromNode='i' fromField='value_changed' toNode='j%d' toField='set_rotation'/>\n" % j)
    x.append("</Scene>\n</X3D>\n")
    return "".join(x)


def x3d_elements(n):
    return "<X3D>\n" + "<a/>\n" * n + "</X3D>\n"


def gltf_three_buffers():
    b = '{"uri":"big.bin","byteLength":1073741824}'
    return '{"asset":{"version":"2.0"},"buffers":[%s,%s,%s]}' % (b, b, b)


def glb_many_buffers(buffers, bin_bytes):
    js = '{"asset":{"version":"2.0"},"buffers":[' + ",".join(['{"byteLength":%d}' % bin_bytes] * buffers) + "]}"
    js += " " * (-len(js) % 4)
    length = 12 + 8 + len(js) + 8 + bin_bytes
    return (b"glTF" + struct.pack("<III", 2, length, len(js)) + b"JSON" + js.encode() +
            struct.pack("<I", bin_bytes) + b"BIN\0" + b"\0" * bin_bytes)


# --- FBX: 32-bit records (7400) ---------------------------------------------------------------
def ps(s):
    s = s.encode() if isinstance(s, str) else s
    return b"S" + struct.pack("<I", len(s)) + s


def pl(v):
    return b"L" + struct.pack("<q", v)


def pd(v):
    return b"D" + struct.pack("<d", v)


class Rec:
    def __init__(self, name, props=(), children=()):
        self.name, self.props, self.children = name.encode(), list(props), list(children)

    def bytes(self, offset):
        body = b"".join(self.props)
        start = offset + 13 + len(self.name) + len(body)
        kids = b""
        for c in self.children:
            kids += c.bytes(start + len(kids))
        if self.children or not self.props:
            kids += b"\0" * 13
        end = start + len(kids)
        return struct.pack("<III", end, len(self.props), len(body)) + bytes([len(self.name)]) + self.name + body + kids


def fbx(top):
    out = b"Kaydara FBX Binary  \0\x1a\0" + struct.pack("<I", 7400)
    for r in top:
        out += r.bytes(len(out))
    return out + b"\0" * 13 + b"\x5a" * 16 + struct.pack("<I", 7400) + b"\0" * 120


def p(name, *values):
    return Rec("P", [ps(name), ps("Vector3D"), ps(""), ps("A")] + list(values))


def fbx_big_template(template_ps, models):
    ps_ = [p("Unused%d" % i, pd(0), pd(0), pd(0)) for i in range(template_ps)]
    ps_.append(p("Lcl Translation", pd(1), pd(2), pd(3)))
    templ = Rec("PropertyTemplate", [ps("FbxNode")], [Rec("Properties70", [], ps_)])
    definitions = Rec("Definitions", [], [Rec("ObjectType", [ps("Model")], [templ])])
    objects = Rec("Objects", [], [Rec("Model", [pl(m), ps(b"m%d\0\1Model" % m), ps("LimbNode")], [Rec("Properties70")])
                                  for m in range(1, models + 1)])
    connections = Rec("Connections", [], [Rec("C", [ps("OO"), pl(m), pl(m - 1)]) for m in range(2, models + 1)])
    return fbx([definitions, objects, connections])


def fbx_many_properties(count):
    r = Rec("Many", [b"C\1" * count])
    data = bytearray(fbx([r]))
    struct.pack_into("<I", data, 27 + 4, count)  # count properties of 2 bytes each
    return bytes(data)


def seeds(large):
    """(target, name, bytes) of every seed"""
    s = []
    def add(target, name, data):
        s.append((target, name, data.encode() if isinstance(data, str) else data))
    depth = 150000 if large else 20000
    for target in ("clip_json", "body_json", "sequence_json", "scene_json"):
        add(target, "hostile-deep-arrays.json", deep(depth))
        add(target, "hostile-deep-objects.json", '{"format":' + deep(depth // 5, '{"a":', "}").replace('{"a":}', '{"a":1}') + "}")
        add(target, "hostile-many-keys.json", many_keys(40000 if large else 5000))
    for target in ("sequence_json", "scene_json"):
        # a body object as deep: the reader wrote it out again recursively (SIGSEGV before)
        add(target, "hostile-deep-body.json", '{"body": ' + deep(depth // 5, '{"a":', "}").replace('{"a":}', '{"a":1}') + "}")
    add("scene_json", "hostile-walled-in-small.json", walled_in_scene(12))
    add("scene_json", "hostile-walled-in.json", walled_in_scene(3000 if large else 600))
    add("clip_json", "hostile-many-values.json", "[" + "0," * 60000 + "0]")  # 8 000 001 would be 16 MB
    add("bvh", "hostile-no-channels.bvh", bvh_no_channels(1500000 if large else 190000))
    add("bvh", "hostile-many-joints.bvh", bvh_many_joints(10001 if large else 2000))
    add("x3d", "hostile-shared-interpolator.x3d", x3d_shared(2000, 21000) if large else x3d_shared(200, 3000))
    if large:
        add("x3d", "hostile-elements.x3d", x3d_elements(1000001))
    add("gltf", "hostile-three-buffers", b"\0" + gltf_three_buffers().encode())
    add("gltf", "hostile-many-buffers", b"\1" + glb_many_buffers(4097, 65536))
    add("fbx_read", "hostile-big-template.fbx", fbx_big_template(30000 if large else 2000, 2000 if large else 50))
    if large:
        add("fbx_read", "hostile-many-properties.fbx", fbx_many_properties(4000001))
    # the character target: the first byte picks the format (0 bvh, 1 glb, 2 gltf, 3 fbx, 4 dae, 5 x3d)
    add("character", "hostile-three-buffers", b"\2" + gltf_three_buffers().encode())
    add("character", "hostile-many-buffers", b"\1" + glb_many_buffers(4097, 65536))
    add("character", "hostile-no-channels", b"\0" + bvh_no_channels(1500000 if large else 190000).encode())
    add("character", "hostile-shared-interpolator", b"\5" + (x3d_shared(2000, 21000) if large else x3d_shared(200, 3000)).encode())
    add("character", "hostile-deep-dae", b"\4" + ("<COLLADA>" + "<node>" * (100000 if large else 20000) + "</COLLADA>").encode())
    return s


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    root, large = sys.argv[1], "--large" in sys.argv[2:]
    limit = 9 << 20 if large else SMALL
    for target, name, data in seeds(large):
        assert len(data) <= limit, "%s/%s: %d bytes, more than %d" % (target, name, len(data), limit)
        os.makedirs(os.path.join(root, target), exist_ok=True)
        with open(os.path.join(root, target, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
