"""A small glTF 2.0 reader, independent of the product's importer (tinygltf).

Reads .glb (JSON + BIN chunks) and .gltf (buffers by relative path or data: URI), accessors
(any component type, normalized, byteStride; sparse accessors are refused), node transforms
(matrix or TRS) flattened to world space, and triangle primitives (mode 4, indexed or not).
Only what the lightmap reference needs: world triangles, their UVs, materials and extras.
"""

import base64
import json
import math
import os
import struct

import numpy as np

_COMPONENT = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_COUNT = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_NORM_DIV = {np.int8: 127.0, np.uint8: 255.0, np.int16: 32767.0, np.uint16: 65535.0}


def decode_data_uri(uri):
    head, _, payload = uri.partition(",")
    if ";base64" not in head:
        raise ValueError("data: URI is not base64: " + head)
    return base64.b64decode(payload)


class Gltf:
    def __init__(self, path):
        self.path = path
        self.folder = os.path.dirname(os.path.abspath(path))
        data = open(path, "rb").read()
        self.bin = None
        if data[:4] == b"glTF":
            version, length = struct.unpack_from("<II", data, 4)
            if version != 2:
                raise ValueError(f"{path}: glb version {version}")
            offset = 12
            while offset < length:
                chunk_len, chunk_type = struct.unpack_from("<II", data, offset)
                chunk = data[offset + 8: offset + 8 + chunk_len]
                if chunk_type == 0x4E4F534A:  # JSON
                    self.json = json.loads(chunk.decode("utf-8"))
                elif chunk_type == 0x004E4942 and self.bin is None:  # BIN
                    self.bin = chunk
                offset += 8 + chunk_len
        else:
            self.json = json.loads(data.decode("utf-8"))
        self._buffers = {}

    def buffer(self, index):
        if index not in self._buffers:
            b = self.json["buffers"][index]
            uri = b.get("uri")
            if uri is None:
                if self.bin is None:
                    raise ValueError("buffer without uri and no BIN chunk")
                self._buffers[index] = self.bin
            elif uri.startswith("data:"):
                self._buffers[index] = decode_data_uri(uri)
            else:
                from urllib.parse import unquote
                self._buffers[index] = open(os.path.join(self.folder, unquote(uri)), "rb").read()
        return self._buffers[index]

    def buffer_view_bytes(self, index):
        v = self.json["bufferViews"][index]
        buf = self.buffer(v["buffer"])
        start = v.get("byteOffset", 0)
        return buf[start: start + v["byteLength"]]

    def accessor(self, index):
        a = self.json["accessors"][index]
        if "sparse" in a:
            raise ValueError(f"accessor {index}: sparse accessors are not supported")
        dtype = np.dtype(_COMPONENT[a["componentType"]]).newbyteorder("<")
        ncomp = _COUNT[a["type"]]
        count = a["count"]
        if "bufferView" not in a:
            return np.zeros((count, ncomp))
        view = self.json["bufferViews"][a["bufferView"]]
        buf = self.buffer(view["buffer"])
        base = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        elem = dtype.itemsize * ncomp
        stride = view.get("byteStride", elem) or elem
        raw = np.frombuffer(buf, dtype=np.uint8, count=(count - 1) * stride + elem, offset=base)
        rows = np.lib.stride_tricks.as_strided(raw, shape=(count, elem), strides=(stride, 1))
        out = np.ascontiguousarray(rows).view(dtype).reshape(count, ncomp).astype(np.float64)
        if a.get("normalized", False):
            t = _COMPONENT[a["componentType"]]
            out = np.maximum(out / _NORM_DIV[t], -1.0)
        return out


def node_local_matrix(node):
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T  # column-major
    t = np.array(node.get("translation", [0, 0, 0]), dtype=np.float64)
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    s = np.array(node.get("scale", [1, 1, 1]), dtype=np.float64)
    r = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    m = np.eye(4)
    m[:3, :3] = r * s[None, :]
    m[:3, 3] = t
    return m


def world_nodes(g):
    """[(node_index, world 4x4)] for every node reachable from the scene (default scene 0)."""
    j = g.json
    scenes = j.get("scenes") or [{"nodes": list(range(len(j.get("nodes", []))))}]
    roots = scenes[j.get("scene", 0)]["nodes"]
    out = []
    stack = [(r, np.eye(4)) for r in roots]
    while stack:
        n, parent = stack.pop()
        world = parent @ node_local_matrix(j["nodes"][n])
        out.append((n, world))
        for c in j["nodes"][n].get("children", []):
            stack.append((c, world))
    return out


def triangles(g):
    """Every triangle of the scene in world space, as a list of dicts per primitive:
    {node, mesh, primitive, material, extras, extensions, world (n,3,3), normals (n,3,3)|None,
     uv {set: (n,3,2)}}; triangle winding follows the glTF front face, also under a mirroring
    node transform (its winding is flipped back)."""
    out = []
    j = g.json
    for n, world in world_nodes(g):
        node = j["nodes"][n]
        if "mesh" not in node:
            continue
        flip = np.linalg.det(world[:3, :3]) < 0
        normal_matrix = np.linalg.inv(world[:3, :3]).T
        for pi, prim in enumerate(j["meshes"][node["mesh"]]["primitives"]):
            if prim.get("mode", 4) != 4:
                continue
            attrs = prim["attributes"]
            pos = g.accessor(attrs["POSITION"])
            if "indices" in prim:
                idx = g.accessor(prim["indices"]).astype(np.int64).reshape(-1)
            else:
                idx = np.arange(pos.shape[0])
            idx = idx[: len(idx) // 3 * 3].reshape(-1, 3)
            if flip:
                idx = idx[:, [0, 2, 1]]
            p = pos @ world[:3, :3].T + world[:3, 3]
            rec = {
                "node": n, "mesh": node["mesh"], "primitive": pi, "material": prim.get("material"),
                "extras": prim.get("extras", {}), "extensions": prim.get("extensions", {}),
                "world": p[idx], "normals": None, "uv": {},
            }
            if "NORMAL" in attrs:
                nn = g.accessor(attrs["NORMAL"]) @ normal_matrix.T
                nn /= np.maximum(np.linalg.norm(nn, axis=1, keepdims=True), 1e-300)
                rec["normals"] = nn[idx]
            k = 0
            while f"TEXCOORD_{k}" in attrs:
                rec["uv"][k] = g.accessor(attrs[f"TEXCOORD_{k}"])[idx]
                k += 1
            out.append(rec)
    return out


def rotation_to_xyz_euler(r):
    """Angles (degrees) a, b, c with r = Rz(c) Ry(b) Rx(a): Radiance's `xform -rx a -ry b -rz c`."""
    sy = -r[2, 0]
    sy = max(-1.0, min(1.0, sy))
    b = math.asin(sy)
    if abs(math.cos(b)) > 1e-9:
        a = math.atan2(r[2, 1], r[2, 2])
        c = math.atan2(r[1, 0], r[0, 0])
    else:  # gimbal lock: fold c into a
        a = math.atan2(-r[1, 2], r[1, 1])
        c = 0.0
    return math.degrees(a), math.degrees(b), math.degrees(c)
