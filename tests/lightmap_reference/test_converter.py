#!/usr/bin/env python3
"""Checks of the glTF → Radiance converter (tests/tools/radiance_scene.py), against closed forms
and against an earlier Radiance run of the classroom through a different converter (mgf2rad).

1. A luminaire (EXT_lights_ies, a synthetic LM-63 file whose four C planes 0/90/180/270 hold
   1000/500/250/125 cd at every γ) 3 m above a black floor, its node turned so that nadir is
   world −Y and C0 world +X (C90 then world −Z), multiplier 2, colour (1, 0.5, 0.5): at four
   floor points 3 m out along C0, C90, C180, C270, E = 2 × Y(colour) × I cos θ / d².
   A wrong nadir, C0 or C90 direction, multiplier or colour each fails it.
2. A KHR_lights_punctual point light (100 cd, colour (1, 0.5, 0.25)) 2 m above the floor.
3. A single-sided black-backed square: light above it reaches a point under it only if the
   back is not black (0 lx expected under it).
4. The classroom work plane: 40 of the 400 points of
   tests/data/references/classroom_work_plane_radiance_ab6.csv (Radiance through mgf2rad, from
   the MGF original), recomputed through this converter from classroom.glb: mean within 1.5%,
   each point within 4% (the two runs' noise).
Exits 0 when all hold.
"""

import base64
import json
import os
import struct
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
sys.path.insert(0, HERE)
import radiance_scene  # noqa: E402
from compare import oconv, rtrace, EFFICACY, Y709  # noqa: E402

IES = """IESNA:LM-63-1995
[TEST] synthetic: four C planes of constant intensity
TILT=NONE
1 -1 1 10 5 1 2 0 0 0
1.0 1.0 10
0 10 20 30 40 50 60 70 80 90
0 90 180 270 360
""" + "\n".join(" ".join([str(v)] * 10) for v in (1000, 500, 250, 125, 1000)) + "\n"


def floor_gltf(path, nodes_extra, root_ext, used, reflectance=0.0, extra_quads=()):
    quads = [([-10, 0, -10], [-10, 0, 10], [10, 0, 10], [10, 0, -10])] + list(extra_quads)
    pos = []
    for q in quads:
        pos += [q[0], q[1], q[2], q[0], q[2], q[3]]
    pos = np.array(pos, dtype=np.float32)
    blob = pos.tobytes()
    j = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": list(range(1 + len(nodes_extra)))}],
        "nodes": [{"mesh": 0}] + nodes_extra,
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [reflectance] * 3 + [1], "metallicFactor": 0}}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3",
                       "min": pos.min(0).tolist(), "max": pos.max(0).tolist()}],
        "bufferViews": [{"buffer": 0, "byteLength": len(blob)}],
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," +
                     base64.b64encode(blob).decode()}],
        "extensionsUsed": used, "extensions": root_ext,
    }
    with open(path, "w") as f:
        json.dump(j, f)


def direct(work, points, normals):
    oconv(work)
    rgb, _ = rtrace(work, np.array(points, float), np.array(normals, float),
                    ["-ab", "0", "-dj", "0", "-ds", "0", "-dc", "1", "-dt", "0"], 1)
    return EFFICACY * rgb @ Y709


def check(name, got, want, tol):
    rel = np.abs(np.asarray(got) - np.asarray(want)) / np.maximum(np.abs(want), 1e-12)
    ok = bool(np.all(rel <= tol)) if np.all(np.asarray(want) > 0) else bool(np.all(np.abs(got) <= tol))
    print(f"{'ok  ' if ok else 'FAIL'} {name}: got {np.round(got, 4).tolist()} want {np.round(want, 4).tolist()}")
    return ok


def main():
    ok = True
    s = np.sqrt(0.5)
    with tempfile.TemporaryDirectory(prefix="radiance_scene_test_") as tmp:
        # 1. IES luminaire, node rotated −90° about X: nadir (−Z) → world −Y, +X stays, +Y → world −Z.
        work = os.path.join(tmp, "ies")
        os.makedirs(work)
        uri = "data:application/x-ies-lm-63;base64," + base64.b64encode(IES.encode()).decode()
        node = {"translation": [0, 3, 0], "rotation": [-np.sin(np.pi / 4), 0, 0, np.cos(np.pi / 4)],
                "extensions": {"EXT_lights_ies": {"light": 0, "multiplier": 2.0, "color": [1, 0.5, 0.5]}}}
        floor_gltf(os.path.join(work, "s.gltf"), [node], {"EXT_lights_ies": {"lights": [{"uri": uri}]}},
                   ["EXT_lights_ies"])
        radiance_scene.convert(os.path.join(work, "s.gltf"), work)
        pts = [[3, 0, 0], [0, 0, -3], [-3, 0, 0], [0, 0, 3]]
        y = float(np.array([1, 0.5, 0.5]) @ Y709)
        want = [2 * y * i * s / 18 for i in (1000, 500, 250, 125)]
        ok &= check("IES C0/C90/C180/C270 at γ=45°", direct(work, pts, [[0, 1, 0]] * 4), want, 0.01)

        # 2. KHR point light.
        work = os.path.join(tmp, "point")
        os.makedirs(work)
        node = {"translation": [0, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}
        floor_gltf(os.path.join(work, "s.gltf"), [node],
                   {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 100, "color": [1, 0.5, 0.25]}]}},
                   ["KHR_lights_punctual"])
        radiance_scene.convert(os.path.join(work, "s.gltf"), work)
        y = float(np.array([1, 0.5, 0.25]) @ Y709)
        pts = [[0, 0, 0], [2, 0, 0], [1, 0, 1]]
        want = [100 * y / 4, 100 * y * s / 8, 100 * y * (2 / np.sqrt(6)) / 6]
        ok &= check("point light I cos θ / d²", direct(work, pts, [[0, 1, 0]] * 3), want, 0.01)

        # 2b. KHR spot light pointing down (node turned −90° about X), the product's a² falloff:
        # a = clamp((cos θ − cos outer) / (cos inner − cos outer), 0, 1).
        work = os.path.join(tmp, "spot")
        os.makedirs(work)
        inner, outer = 0.2, 0.6
        node = {"translation": [0, 2, 0], "rotation": [-np.sin(np.pi / 4), 0, 0, np.cos(np.pi / 4)],
                "extensions": {"KHR_lights_punctual": {"light": 0}}}
        floor_gltf(os.path.join(work, "s.gltf"), [node],
                   {"KHR_lights_punctual": {"lights": [{"type": "spot", "intensity": 100,
                                                        "spot": {"innerConeAngle": inner, "outerConeAngle": outer}}]}},
                   ["KHR_lights_punctual"])
        radiance_scene.convert(os.path.join(work, "s.gltf"), work)
        thetas = np.array([0.1, 0.4, 0.5, 0.7])
        pts = [[2 * np.tan(t), 0, 0] for t in thetas]
        a = np.clip((np.cos(thetas) - np.cos(outer)) / (np.cos(inner) - np.cos(outer)), 0, 1)
        want = 100 * a * a * np.cos(thetas) ** 3 / 4  # cos θ / d², d = 2 / cos θ
        got = direct(work, pts, [[0, 1, 0]] * 4)
        ok &= check("spot light cone falloff", got[:3], want[:3], 0.01)
        ok &= check("spot light dark outside its cone", got[3:], [0.0], 1e-6)

        # 2c. KHR directional light, 1000 lx on a surface facing it, turned 60° from the zenith.
        work = os.path.join(tmp, "sun")
        os.makedirs(work)
        q = [-np.sin(np.pi / 4), 0, 0, np.cos(np.pi / 4)]  # down
        tilt = [0, 0, np.sin(np.pi / 6), np.cos(np.pi / 6)]  # then 60° about world Z
        w1, x1, y1, z1 = q[3], *q[:3]
        w2, x2, y2, z2 = tilt[3], *tilt[:3]
        rot = [w2 * x1 + x2 * w1 + y2 * z1 - z2 * y1, w2 * y1 - x2 * z1 + y2 * w1 + z2 * x1,
               w2 * z1 + x2 * y1 - y2 * x1 + z2 * w1, w2 * w1 - x2 * x1 - y2 * y1 - z2 * z1]
        node = {"rotation": rot, "extensions": {"KHR_lights_punctual": {"light": 0}}}
        floor_gltf(os.path.join(work, "s.gltf"), [node],
                   {"KHR_lights_punctual": {"lights": [{"type": "directional", "intensity": 1000}]}},
                   ["KHR_lights_punctual"])
        radiance_scene.convert(os.path.join(work, "s.gltf"), work)
        ok &= check("directional light 1000 lx at 60° from the zenith", direct(work, [[0, 0, 0]], [[0, 1, 0]]),
                    [500.0], 0.01)

        # 3. Single-sided: a white square at y = 1 facing up, lit from above; a point under it
        # looking up sees its black back (0), one above it looking down sees its white front.
        work = os.path.join(tmp, "side")
        os.makedirs(work)
        node = {"translation": [0, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}
        floor_gltf(os.path.join(work, "s.gltf"), [node],
                   {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 100}]}},
                   ["KHR_lights_punctual"], reflectance=0.5,
                   extra_quads=[([-1, 1, -1], [-1, 1, 1], [1, 1, 1], [1, 1, -1])])
        radiance_scene.convert(os.path.join(work, "s.gltf"), work)
        oconv(work)
        rgb, _ = rtrace(work, np.array([[0, 0.99, 0], [0, 1.01, 0]]), np.array([[0, 1, 0], [0, -1, 0]]),
                        ["-ab", "1", "-ad", "2048", "-aa", "0", "-dj", "0", "-ds", "0"], 1)
        lux = EFFICACY * rgb @ Y709
        # Above: the square's front, ρ E / π radiance with E ≈ 100 cd / 1 m² near the axis; below:
        # its back is black and the floor beneath is shadowed by it: nearly nothing.
        ok &= check("single-sided: black back seen from below", [lux[0]], [0.0], 0.5)
        ok &= check("single-sided: lit front seen from above (> 20 lx)", [float(lux[1] > 20)], [1.0], 0)

        # 4. Classroom work plane against the mgf2rad reference.
        work = os.path.join(tmp, "classroom")
        radiance_scene.convert(os.path.join(REPO, "tests", "data", "scenes", "classroom.glb"), work)
        oconv(work)
        ref = np.loadtxt(os.path.join(REPO, "tests", "data", "references", "classroom_work_plane_radiance_ab6.csv"),
                         delimiter=",", skiprows=1)[::10]
        rgb, dt = rtrace(work, ref[:, :3], ref[:, 3:6],
                         ["-ab", "12", "-ad", "1024", "-aa", "0", "-lw", "1e-5", "-dj", "0.7", "-ds", "0.05"], 1)
        lux = EFFICACY * rgb @ Y709
        rel = lux / ref[:, 6] - 1
        good = abs(rel.mean()) < 0.015 and np.abs(rel).max() < 0.04
        print(f"{'ok  ' if good else 'FAIL'} classroom work plane, {len(rel)} points ({dt:.0f} s): mean {100 * rel.mean():+.2f}%, "
              f"worst {100 * np.abs(rel).max():.2f}% against Radiance via mgf2rad")
        ok &= good
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
