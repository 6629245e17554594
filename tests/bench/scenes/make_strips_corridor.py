#!/usr/bin/env python3
"""Writes strips_corridor.gltf: a scene of thin polygons for the strip-threshold experiment.

A corridor 16 m long, 2.4 m wide and 2.8 m high, lit by eight emissive strips 1.2 m x 0.08 m
under the ceiling (3000 cd/m2), with a 0.3 m deep shelf along one wall at 1.6 m, a 0.06 m
handrail along the other at 0.9 m and twelve vertical fins 0.05 m x 2 m on the shelf's wall:
polygons of aspect 15 to 270, where the non-standard decomposition cuts strips.
Deterministic; run it again to rebuild the committed file:
    python3 tests/bench/scenes/make_strips_corridor.py tests/bench/scenes/strips_corridor.gltf
"""
import base64
import json
import struct
import sys

L, W, H = 16.0, 2.4, 2.8
positions, indices_by_material = [], {}


def quad(a, b, c, d, material):
    """A quad a-b-c-d, counter-clockwise seen from the side it faces."""
    base = len(positions)
    positions.extend([a, b, c, d])
    indices_by_material.setdefault(material, []).extend([base, base + 1, base + 2, base, base + 2, base + 3])


def box(lo, hi, material):
    """The six outward faces of the axis-aligned box [lo, hi]."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    quad((x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0), material)  # top, +y
    quad((x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1), material)  # bottom, -y
    quad((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1), material)  # +z
    quad((x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0), material)  # -z
    quad((x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1), material)  # +x
    quad((x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0), material)  # -x


# The room's inner faces (normals inward).
quad((0, 0, 0), (0, 0, W), (L, 0, W), (L, 0, 0), "floor")
quad((0, H, 0), (L, H, 0), (L, H, W), (0, H, W), "ceiling")
quad((0, 0, 0), (L, 0, 0), (L, H, 0), (0, H, 0), "wall")  # z = 0, facing +z
quad((0, 0, W), (0, H, W), (L, H, W), (L, 0, W), "wall")  # z = W, facing -z
quad((0, 0, 0), (0, H, 0), (0, H, W), (0, 0, W), "wall")  # x = 0, facing +x
quad((L, 0, 0), (L, 0, W), (L, H, W), (L, H, 0), "wall")  # x = L, facing -x
for k in range(8):
    x = 1.0 + 2.0 * k - 0.6
    y = H - 0.01
    quad((x, y, 1.16), (x + 1.2, y, 1.16), (x + 1.2, y, 1.24), (x, y, 1.24), "strip")  # facing -y
box((0.2, 1.56, 0.0), (L - 0.2, 1.60, 0.30), "shelf")
box((0.2, 0.87, W - 0.06), (L - 0.2, 0.93, W), "rail")
for k in range(12):
    x = 1.5 + 1.2 * k
    box((x, 0.4, 0.30), (x + 0.05, 2.4, 0.34), "fin")

materials = {
    "floor": {"pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.3, 0.3, 1]}},
    "ceiling": {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1]}},
    "wall": {"pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.6, 1]}},
    "shelf": {"pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.6, 0.5, 1]}},
    "rail": {"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1]}},
    "fin": {"pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1]}},
    "strip": {"pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1]}, "emissiveFactor": [1, 1, 1],
              "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 3000.0}}},
}
names = list(materials)
blob = b"".join(struct.pack("<3f", *p) for p in positions)
primitives, views, accessors = [], [], []
views.append({"buffer": 0, "byteOffset": 0, "byteLength": len(blob), "target": 34962})
lo = [min(p[i] for p in positions) for i in range(3)]
hi = [max(p[i] for p in positions) for i in range(3)]
accessors.append({"bufferView": 0, "componentType": 5126, "count": len(positions), "type": "VEC3", "min": lo, "max": hi})
for name in names:
    idx = indices_by_material.get(name, [])
    data = b"".join(struct.pack("<I", i) for i in idx)
    views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": 34963})
    accessors.append({"bufferView": len(views) - 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"})
    blob += data
    primitives.append({"attributes": {"POSITION": 0}, "indices": len(accessors) - 1, "material": names.index(name)})
gltf = {
    "asset": {"version": "2.0", "generator": "tests/bench/scenes/make_strips_corridor.py"},
    "extensionsUsed": ["KHR_materials_emissive_strength"],
    "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "corridor"}],
    "meshes": [{"primitives": primitives}],
    "materials": [dict(materials[n], name=n) for n in names],
    "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    "bufferViews": views, "accessors": accessors,
}
with open(sys.argv[1] if len(sys.argv) > 1 else "strips_corridor.gltf", "w") as f:
    json.dump(gltf, f, indent=1)
