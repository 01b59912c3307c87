#!/usr/bin/env python3
"""An independent reference for `vergence skin`: a glTF 2.0 model skinned by the glTF
formulas, in plain Python (no numpy, nothing from Vergence).

    python3 gltf_skin.py MODEL.gltf|MODEL.glb CLIP_INDEX TIME > out.json

Prints {"meshes": [{"name", "positions", "normals"}]} for every node that has a mesh and a
skin, each skinned primitive's vertices in glTF order, in world coordinates:

    p' = sum_i w_i * globalJoint_i * inverseBind_i * p      (the mesh node's transform ignored)
    n' = normalize(cofactor(sum_i w_i * M_i) * n)           (the upper 3x3's cofactor matrix)

with weights normalized to sum to 1. Animation (glTF 2.0 section 3.11 and Appendix C):
times clamp to the first and last key; LINEAR lerps translations and scales and slerps
rotations (keys normalized to unit length first: some files store them slightly off);
STEP holds the key; CUBICSPLINE is the Hermite spline with tangents scaled by the key
interval. A rotation sampled is normalized. Node matrices are T * R * S, or `matrix`.
"""
import base64
import json
import math
import struct
import sys


def load(path):
    data = open(path, "rb").read()
    if data[:4] == b"glTF":
        length = struct.unpack_from("<I", data, 8)[0]
        off, doc, bin_chunk = 12, None, None
        while off < length:
            clen, ctype = struct.unpack_from("<II", data, off)
            chunk = data[off + 8: off + 8 + clen]
            if ctype == 0x4E4F534A:
                doc = json.loads(chunk.decode("utf-8"))
            elif ctype == 0x004E4942:
                bin_chunk = chunk
            off += 8 + clen
        buffers = []
        for b in doc.get("buffers", []):
            buffers.append(bin_chunk if "uri" not in b else read_uri(b["uri"], path))
        return doc, buffers
    doc = json.loads(data.decode("utf-8"))
    return doc, [read_uri(b["uri"], path) for b in doc.get("buffers", [])]


def read_uri(uri, path):
    if uri.startswith("data:"):
        return base64.b64decode(uri.split(",", 1)[1])
    import os
    return open(os.path.join(os.path.dirname(path), uri), "rb").read()


COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
FORMATS = {5120: ("b", 1), 5121: ("B", 1), 5122: ("h", 2), 5123: ("H", 2), 5125: ("I", 4), 5126: ("f", 4)}


def accessor(doc, buffers, index):
    a = doc["accessors"][index]
    n = COMPONENTS[a["type"]]
    fmt, size = FORMATS[a["componentType"]]
    view = doc["bufferViews"][a["bufferView"]]
    buf = buffers[view["buffer"]]
    stride = view.get("byteStride", n * size)
    base = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    out = []
    for i in range(a["count"]):
        vals = list(struct.unpack_from("<" + fmt * n, buf, base + i * stride))
        if a.get("normalized"):
            scale = {5121: 255.0, 5123: 65535.0, 5120: 127.0, 5122: 32767.0}[a["componentType"]]
            vals = [max(v / scale, -1.0) for v in vals]
        out.append(vals)
    return out


def mat_mul(a, b):  # 4x4, row-major lists
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def from_column_major(m):
    return [[m[c * 4 + r] for c in range(4)] for r in range(4)]


def trs(t, q, s):
    x, y, z, w = q
    r = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return [[r[0][0] * s[0], r[0][1] * s[1], r[0][2] * s[2], t[0]],
            [r[1][0] * s[0], r[1][1] * s[1], r[1][2] * s[2], t[1]],
            [r[2][0] * s[0], r[2][1] * s[1], r[2][2] * s[2], t[2]],
            [0, 0, 0, 1]]


def normalize(v):
    length = math.sqrt(sum(c * c for c in v))
    return [c / length for c in v] if length > 0 else v


def slerp(a, b, u):
    d = sum(x * y for x, y in zip(a, b))
    if d < 0:
        b, d = [-c for c in b], -d
    if d > 0.9995:
        return normalize([x + u * (y - x) for x, y in zip(a, b)])
    theta = math.acos(min(d, 1.0))
    sa, sb = math.sin((1 - u) * theta) / math.sin(theta), math.sin(u * theta) / math.sin(theta)
    return [sa * x + sb * y for x, y in zip(a, b)]


def sample(times, values, interpolation, t, rotation):
    cubic = interpolation == "CUBICSPLINE"
    def val(k):
        return values[3 * k + 1] if cubic else values[k]
    def done(v):
        return normalize(v) if rotation else v
    if t <= times[0] or len(times) == 1:
        return done(val(0))
    if t >= times[-1]:
        return done(val(len(times) - 1))
    k = max(i for i in range(len(times)) if times[i] <= t)
    t0, t1 = times[k], times[k + 1]
    d = t1 - t0
    u = (t - t0) / d if d > 0 else 0.0
    if interpolation == "STEP":
        return done(val(k))
    if not cubic:
        if rotation:
            return done(slerp(normalize(val(k)), normalize(val(k + 1)), u))
        return [x + u * (y - x) for x, y in zip(val(k), val(k + 1))]
    vk, bk, vk1, ak1 = values[3 * k + 1], values[3 * k + 2], values[3 * (k + 1) + 1], values[3 * (k + 1)]
    u2, u3 = u * u, u * u * u
    return done([(2 * u3 - 3 * u2 + 1) * vk[i] + (u3 - 2 * u2 + u) * d * bk[i] + (-2 * u3 + 3 * u2) * vk1[i] +
                 (u3 - u2) * d * ak1[i] for i in range(len(vk))])


def main():
    path, clip, t = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    doc, buffers = load(path)
    nodes = doc.get("nodes", [])
    local_trs = []
    for n in nodes:
        local_trs.append([list(n.get("translation", [0, 0, 0])), normalize(list(n.get("rotation", [0, 0, 0, 1]))),
                          list(n.get("scale", [1, 1, 1]))])
    animated = set()
    if clip >= 0 and doc.get("animations"):
        anim = doc["animations"][clip]
        for ch in anim["channels"]:
            path_name = ch["target"]["path"]
            if path_name == "weights":
                continue
            s = anim["samplers"][ch["sampler"]]
            times = [v[0] for v in accessor(doc, buffers, s["input"])]
            values = accessor(doc, buffers, s["output"])
            v = sample(times, values, s.get("interpolation", "LINEAR"), t, path_name == "rotation")
            node = ch["target"]["node"]
            animated.add(node)
            local_trs[node][{"translation": 0, "rotation": 1, "scale": 2}[path_name]] = v
    parent = {}
    for i, n in enumerate(nodes):
        for c in n.get("children", []):
            parent[c] = i
    cache = {}
    def global_matrix(i):
        if i in cache:
            return cache[i]
        n = nodes[i]
        local = from_column_major(n["matrix"]) if "matrix" in n and i not in animated else trs(*local_trs[i])
        g = local if i not in parent else mat_mul(global_matrix(parent[i]), local)
        cache[i] = g
        return g
    meshes_out = []
    for ni, n in enumerate(nodes):
        if "mesh" not in n or "skin" not in n:
            continue
        skin = doc["skins"][n["skin"]]
        ibms = accessor(doc, buffers, skin["inverseBindMatrices"]) if "inverseBindMatrices" in skin else None
        joints = []
        for j, jn in enumerate(skin["joints"]):
            ibm = from_column_major(ibms[j]) if ibms else [[float(r == c) for c in range(4)] for r in range(4)]
            joints.append(mat_mul(global_matrix(jn), ibm))
        mesh = doc["meshes"][n["mesh"]]
        prims = mesh["primitives"]
        for k, p in enumerate(prims):
            attrs = p["attributes"]
            if "JOINTS_0" not in attrs:
                continue
            pos = accessor(doc, buffers, attrs["POSITION"])
            nor = accessor(doc, buffers, attrs["NORMAL"]) if "NORMAL" in attrs else None
            sets = []
            s = 0
            while "JOINTS_%d" % s in attrs:
                sets.append((accessor(doc, buffers, attrs["JOINTS_%d" % s]), accessor(doc, buffers, attrs["WEIGHTS_%d" % s])))
                s += 1
            out_p, out_n = [], []
            for v in range(len(pos)):
                total = sum(sum(w[v]) for _, w in sets)
                m = [[0.0] * 4 for _ in range(4)]
                for js, ws in sets:
                    for c in range(4):
                        w = ws[v][c] / total if total > 0 else 0.0
                        if w == 0:
                            continue
                        jm = joints[int(js[v][c])]
                        for r in range(4):
                            for q in range(4):
                                m[r][q] += w * jm[r][q]
                x, y, z = pos[v]
                out_p += [m[r][0] * x + m[r][1] * y + m[r][2] * z + m[r][3] for r in range(3)]
                if nor:
                    c0 = [m[0][0], m[1][0], m[2][0]]
                    c1 = [m[0][1], m[1][1], m[2][1]]
                    c2 = [m[0][2], m[1][2], m[2][2]]
                    def cross(a, b):
                        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
                    k0, k1, k2 = cross(c1, c2), cross(c2, c0), cross(c0, c1)  # cofactor columns
                    nx, ny, nz = nor[v]
                    out_n += normalize([k0[i] * nx + k1[i] * ny + k2[i] * nz for i in range(3)])
            name = mesh.get("name") or n.get("name") or "mesh %d" % n["mesh"]
            if len(prims) > 1:
                name += "#%d" % k
            meshes_out.append({"name": name, "positions": out_p, "normals": out_n})
    json.dump({"meshes": meshes_out}, sys.stdout)
    print()


if __name__ == "__main__":
    main()
