#!/usr/bin/env python3
"""Converts a glTF scene (a bake's scene.glb, or an input .gltf/.glb) into a Radiance scene.

Independent of the product: the glTF is read by tests/tools/gltf_mini.py, lights by ies2rad.
What it writes, following the product's reading of glTF (docs/scenes.md, docs/outputs.md):

- every triangle a Radiance `polygon` in world coordinates (glTF counter-clockwise front face =
  Radiance's right-hand-rule normal);
- a material's reflectance = baseColorFactor (RGB), as Radiance `plastic` with no specular
  component (base colour textures are refused: the product multiplies by their mean);
- single-sided materials: the product's back side "blocks light and receives none", so the
  polygon is a `mixfunc` of the plastic (front, Rdot > 0) and a black plastic (back);
  double-sided materials reflect on both sides: plain `plastic`. scene.glb carries a
  double-sided polygon as two coincident single-sided triangles of opposite winding (a
  single-sided clone of the material): such pairs with equal reflectance become one plastic
  polygon; unequal pairs stay two single-sided polygons moved apart by 1e-6 of the scene
  diagonal along their own normals, so each side is hit first from its own half-space;
- emissive materials: Radiance `light` (one-sided, as the product emits from the front only),
  radiance per channel = emissiveFactor × emissiveStrength (cd/m²) / 179; the product's
  emitters also reflect (B = E + ρH), which `light` cannot: `emitter_reflection` adds
  ρ·E/π per triangle (E measured by a first Radiance pass, see compare.py);
- EXT_lights_ies on nodes: the data: URI (or bufferView) decoded, `ies2rad -dm` (nadir −Z,
  C0 along +X, C90 along +Y, as source.cal's src_theta/src_phi), multiplier by `-m`, colour
  per channel on the `light` values; placed by the node's world origin and the orthonormal
  frame the product uses (z = world·Z normalised, x = world·X made perpendicular to it);
- KHR_lights_punctual point and spot lights as small spheres (spot: the product's
  a² cone falloff through a brightfunc), directional lights as a 0.5° `source`.

Radiance's units: W/m² per channel with 179 lm/W, so lux = 179 × (0.2126 R + 0.7152 G + 0.0722 B)
for these Rec.709 channels (the scene is linear per channel, so any fixed weights apply).
"""

import argparse
import math
import os
import re
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf_mini  # noqa: E402

EFFICACY = 179.0
REC709_Y = np.array([0.2126, 0.7152, 0.0722])


def radiance_env():
    """PATH and RAYPATH for pyradiance's binaries and library (the current folder first)."""
    env = dict(os.environ)
    try:
        import pyradiance
        root = os.path.dirname(pyradiance.__file__)
        env["PATH"] = os.path.join(root, "bin") + os.pathsep + env.get("PATH", "")
        env["RAYPATH"] = os.pathsep.join([".", os.path.join(root, "lib")])
    except ImportError:  # a system Radiance
        env.setdefault("RAYPATH", ".:/usr/local/lib/ray:/usr/share/radiance")
    return env


def material_props(j, index):
    if index is None:
        return {"rho": np.array([1.0, 1.0, 1.0]), "emit": np.zeros(3), "double": False, "name": "default"}
    m = j["materials"][index]
    pbr = m.get("pbrMetallicRoughness", {})
    if "baseColorTexture" in pbr or "emissiveTexture" in m:
        raise ValueError(f"material {index}: textures are not supported by this converter")
    base = pbr.get("baseColorFactor", [1, 1, 1, 1])
    rho = np.minimum(np.array(base[:3], dtype=float), 0.999)  # the product clamps at 0.999
    strength = m.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
    emit = np.array(m.get("emissiveFactor", [0, 0, 0]), dtype=float) * strength
    return {"rho": rho, "emit": emit, "double": bool(m.get("doubleSided", False)), "name": m.get("name", str(index))}


def fmt(v):
    return " ".join(f"{x:.9g}" for x in v)


def polygon(out, mod, name, tri):
    out.append(f"{mod} polygon {name}\n0\n0\n9 {fmt(tri[0])}\n  {fmt(tri[1])}\n  {fmt(tri[2])}\n")


class Converted:
    """What the comparison needs besides the .rad files."""

    def __init__(self):
        self.emitters = []  # (tri world (3,3), normal, area, rho, emit cd/m² rgb)
        self.triangles = 0
        self.merged_pairs = 0
        self.single_sided = 0
        self.lights = 0
        self.warnings = []


def frame_from_world(world):
    """The product's luminaire frame (engine/scene/luminaire.cpp: photometricLight)."""
    m = world[:3, :3]
    z = m @ np.array([0.0, 0.0, 1.0])
    x = m @ np.array([1.0, 0.0, 0.0])
    x = x - np.dot(x, z) / np.dot(z, z) * z
    z = z / np.linalg.norm(z)
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z]), world[:3, 3].copy()


def ies_light(out_dir, name, ies_bytes, world, multiplier, colour):
    ies_path = os.path.join(out_dir, name + ".ies")
    with open(ies_path, "wb") as f:
        f.write(ies_bytes)
    if re.search(rb"TILT\s*=\s*(INCLUDE|[^N\s])", ies_bytes):
        raise ValueError(f"{name}: TILT data is not supported by this converter")
    subprocess.run(["ies2rad", "-dm", "-c", "1", "1", "1", "-m", repr(float(multiplier)), "-o", name, ies_path],
                   cwd=out_dir, env=radiance_env(), check=True, capture_output=True)
    text = open(os.path.join(out_dir, name + ".rad")).read()

    # Colour per channel on every light material's 3 values (ies2rad writes "3 1 1 1" for -c 1 1 1).
    def recolour(mt):
        vals = [float(v) for v in mt.group(2).split()]
        return mt.group(1) + fmt([v * c for v, c in zip(vals, colour)])

    text, n = re.subn(r"('[^']*' light '[^']*'\s*\n0\s*\n0\s*\n3 )([^\n]+)", recolour, text)
    if n == 0:
        raise ValueError(f"{name}: no light material in ies2rad's output")
    open(os.path.join(out_dir, name + ".rad"), "w").write(text)
    r, t = frame_from_world(world)
    a, b, c = gltf_mini.rotation_to_xyz_euler(r)
    placed = subprocess.run(["xform", "-rx", repr(a), "-ry", repr(b), "-rz", repr(c), "-t", *(repr(float(v)) for v in t),
                             name + ".rad"], cwd=out_dir, env=radiance_env(), check=True, capture_output=True, text=True).stdout
    return placed


def punctual_light(name, light, world):
    colour = np.array(light.get("color", [1, 1, 1]), dtype=float)
    intensity = float(light.get("intensity", 1.0))
    pos = world[:3, 3]
    d = world[:3, :3] @ np.array([0.0, 0.0, -1.0])
    d /= np.linalg.norm(d)
    kind = light["type"]
    if light.get("range"):
        raise ValueError(f"{name}: punctual light range is not supported by this converter")
    if kind == "directional":
        half = math.radians(0.25)
        omega = 2 * math.pi * (1 - math.cos(half))
        rad = colour * intensity / EFFICACY / omega  # lux on a facing surface = L Ω
        return (f"void light {name}_mat\n0\n0\n3 {fmt(rad)}\n"
                f"{name}_mat source {name}\n0\n0\n4 {fmt(-d)} 0.5\n")
    r = 0.001
    rad = colour * intensity / EFFICACY / (math.pi * r * r)  # I = L π r² for a sphere
    if kind == "point":
        return f"void light {name}_mat\n0\n0\n3 {fmt(rad)}\n{name}_mat sphere {name}\n0\n0\n4 {fmt(pos)} {r}\n"
    if kind == "spot":
        spot = light.get("spot", {})
        inner, outer = spot.get("innerConeAngle", 0.0), spot.get("outerConeAngle", math.pi / 4)
        scale = 1.0 / max(0.001, math.cos(inner) - math.cos(outer))
        # D points from the lit point toward the light: the emission direction is −D.
        dx, dy, dz = (float(v) for v in d)
        expr = (f"spot_cd = -(Dx*{dx!r} + Dy*{dy!r} + Dz*{dz!r}); "
                f"spot_a = max(0, min(1, (spot_cd - {math.cos(outer)!r}) * {scale!r})); spot_f = spot_a*spot_a;")
        return (f"void brightfunc {name}_cone\n2 spot_f {name}.cal\n0\n0\n"
                f"{name}_cone light {name}_mat\n0\n0\n3 {fmt(rad)}\n"
                f"{name}_mat sphere {name}\n0\n0\n4 {fmt(pos)} {r}\n"), (name + ".cal", expr)
    raise ValueError(f"{name}: light type {kind} not supported")


def convert(glb_path, out_dir, emitter_reflection=None):
    """Writes out_dir/scene.rad (and the light files); returns a Converted."""
    os.makedirs(out_dir, exist_ok=True)
    g = gltf_mini.Gltf(glb_path)
    j = g.json
    info = Converted()
    prims = gltf_mini.triangles(g)
    mats = {}
    tris, tri_mat = [], []
    for p in prims:
        mi = p["material"]
        if mi not in mats:
            mats[mi] = material_props(j, mi)
        tris.append(p["world"])
        tri_mat.extend([mi] * len(p["world"]))
    tris = np.concatenate(tris) if tris else np.zeros((0, 3, 3))
    info.triangles = len(tris)
    lo, hi = tris.reshape(-1, 3).min(0), tris.reshape(-1, 3).max(0)
    diag = float(np.linalg.norm(hi - lo))
    q = 1e-6 * diag
    cross = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    area2 = np.linalg.norm(cross, axis=1)
    normals = cross / np.maximum(area2, 1e-300)[:, None]

    # Coincident triangles of opposite winding: the two sides of one double-sided polygon.
    keys = {}
    for i, t in enumerate(tris):
        k = tuple(sorted(tuple(np.round(v / q).astype(np.int64)) for v in t))
        keys.setdefault(k, []).append(i)
    partner = -np.ones(len(tris), dtype=np.int64)
    same = -np.ones(len(tris), dtype=np.int64)  # the first of ≥ 3 coincident, equal, non-emissive ones
    for group in keys.values():
        if len(group) == 2 and np.dot(normals[group[0]], normals[group[1]]) < -0.999:
            partner[group[0]], partner[group[1]] = group[1], group[0]
        elif len(group) > 2:
            ms = [mats[tri_mat[i]] for i in group]
            if all(not np.any(m["emit"] > 0) and np.allclose(m["rho"], ms[0]["rho"], atol=1e-9) for m in ms):
                for i in group:
                    same[i] = group[0]

    out = ["# radiance_scene.py from " + os.path.basename(glb_path) + "\n",
           "void plastic rs_black\n0\n0\n5 0 0 0 0 0\n"]
    with open(os.path.join(out_dir, "rs_side.cal"), "w") as f:
        f.write("front = if(Rdot, 1, 0);\n")
    declared = set()

    def plastic(mi):
        name = f"rs_m{mi}"
        if name not in declared:
            out.append(f"void plastic {name}\n0\n0\n5 {fmt(mats[mi]['rho'])} 0 0\n")
            out.append(f"void mixfunc {name}_1s\n4 {name} rs_black front rs_side.cal\n0\n0\n")
            declared.add(name)
        return name

    for i, t in enumerate(tris):
        if area2[i] <= 0:
            continue
        mi = tri_mat[i]
        m = mats[mi]
        emissive = np.any(m["emit"] > 0)
        pi = partner[i]
        if same[i] >= 0:
            # Several coincident copies of one reflectance (a double-sided pair already in the
            # input, each side split again by the export): one double-sided plastic polygon.
            if same[i] == i:
                info.merged_pairs += 1
                polygon(out, plastic(mi), f"t{i}", t)
            continue
        if emissive:
            rad = m["emit"] / EFFICACY
            if emitter_reflection is not None:
                rad = rad + emitter_reflection[len(info.emitters)]
            info.emitters.append((t, normals[i], area2[i] / 2, m["rho"], m["emit"]))
            out.append(f"void light rs_e{i}\n0\n0\n3 {fmt(rad)}\n")
            tt = t + normals[i] * q if pi >= 0 else t
            polygon(out, f"rs_e{i}", f"t{i}", tt)
            continue
        if pi >= 0:
            mp = mats[tri_mat[pi]]
            if not np.any(mp["emit"] > 0) and np.allclose(mp["rho"], m["rho"], atol=1e-9):
                if pi < i:
                    continue  # the pair is written once, by its first triangle
                info.merged_pairs += 1
                polygon(out, plastic(mi), f"t{i}", t)
                continue
            info.single_sided += 1
            polygon(out, plastic(mi) + "_1s", f"t{i}", t + normals[i] * q)
            continue
        if m["double"]:
            polygon(out, plastic(mi), f"t{i}", t)
        else:
            info.single_sided += 1
            polygon(out, plastic(mi) + "_1s", f"t{i}", t)

    # Lights on nodes.
    ies_root = j.get("extensions", {}).get("EXT_lights_ies", {}).get("lights", [])
    punctual_root = j.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    for n, world in gltf_mini.world_nodes(g):
        node = j["nodes"][n]
        ext = node.get("extensions", {})
        if "EXT_lights_ies" in ext:
            e = ext["EXT_lights_ies"]
            src = ies_root[e["light"]]
            if "uri" in src and src["uri"].startswith("data:"):
                data = gltf_mini.decode_data_uri(src["uri"])
            elif "uri" in src:
                from urllib.parse import unquote
                data = open(os.path.join(g.folder, unquote(src["uri"])), "rb").read()
            else:
                data = g.buffer_view_bytes(src["bufferView"])
            out.append(ies_light(out_dir, f"rs_ies{n}", data, world, e.get("multiplier", 1.0),
                                 e.get("color", [1.0, 1.0, 1.0])))
            info.lights += 1
        elif "KHR_lights_punctual" in ext:
            res = punctual_light(f"rs_pl{n}", punctual_root[ext["KHR_lights_punctual"]["light"]], world)
            if isinstance(res, tuple):
                res, (cal_name, cal) = res
                with open(os.path.join(out_dir, cal_name), "w") as f:
                    f.write(cal + "\n")
            out.append(res)
            info.lights += 1
    with open(os.path.join(out_dir, "scene.rad"), "w") as f:
        f.writelines(out)
    return info


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("out_dir")
    a = ap.parse_args()
    info = convert(a.scene, a.out_dir)
    print(f"{info.triangles} triangles, {info.merged_pairs} double-sided pairs merged, {info.single_sided} "
          f"single-sided, {len(info.emitters)} emissive, {info.lights} lights -> {a.out_dir}/scene.rad")


if __name__ == "__main__":
    main()
