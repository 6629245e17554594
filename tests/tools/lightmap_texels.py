#!/usr/bin/env python3
"""Random lightmap texels of a bake, read the way an engine reads them.

Picks texels "well inside their triangles": a triangle of scene.glb drawn by world area, a
random barycentric point that lies at least `margin` texels (default 1.5) from each of the
triangle's edges in its TEXCOORD_1 chart, so the 2 × 2 texels bilinear sampling blends all have
their centres inside that triangle. For each: the world position, the face normal (the glTF
front face: counter-clockwise winding, flipped under a mirroring node transform) and the
lightmap value there, bilinear in the EXR page at UV1 (glTF convention: uv (0, 0) is the
image's top-left corner, pixel centres at (i + 0.5) / w), with luminance
Y = 0.2126 R + 0.7152 G + 0.0722 B (lux).

A primitive's page comes from extras.lightmap {uri, page, texCoord} or from the vendor
extension extensions.RADIOSITY_lightmap {page, texCoord} (uri then from asset.extras.lightmaps,
or lightmaps/page_NNN.exr).
"""

import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf_mini  # noqa: E402

REC709_Y = np.array([0.2126, 0.7152, 0.0722])


def read_exr_rgb(path):
    """(h, w, 3) float64 linear RGB of an OpenEXR file (row 0 = top of the image)."""
    import OpenEXR
    with OpenEXR.File(path) as f:
        part = f.parts[0]
        ch = part.channels
        if "RGB" in ch:
            px = np.asarray(ch["RGB"].pixels, dtype=np.float64)
        elif "RGBA" in ch:
            px = np.asarray(ch["RGBA"].pixels, dtype=np.float64)[..., :3]
        else:
            px = np.stack([np.asarray(ch[c].pixels, dtype=np.float64) for c in ("R", "G", "B")], axis=-1)
    return px


def bilinear(img, u, v):
    h, w, _ = img.shape
    x = u * w - 0.5
    y = v * h - 0.5
    x0 = int(np.floor(x))
    y0 = int(np.floor(y))
    fx, fy = x - x0, y - y0
    xs = np.clip([x0, x0 + 1], 0, w - 1)
    ys = np.clip([y0, y0 + 1], 0, h - 1)
    top = img[ys[0], xs[0]] * (1 - fx) + img[ys[0], xs[1]] * fx
    bot = img[ys[1], xs[0]] * (1 - fx) + img[ys[1], xs[1]] * fx
    return top * (1 - fy) + bot * fy


def lightmap_ref(j, prim):
    """(uri, texCoord) of a primitive's lightmap, or None."""
    ref = prim.get("extras", {}).get("lightmap") if isinstance(prim.get("extras"), dict) else None
    if ref is None:
        ref = prim.get("extensions", {}).get("RADIOSITY_lightmap")
    if ref is None:
        return None
    uri = ref.get("uri")
    if uri is None:
        page = ref["page"]
        pages = j.get("asset", {}).get("extras", {}).get("lightmaps", {})
        listed = pages.get("pages") if isinstance(pages, dict) else pages
        if isinstance(listed, list) and page < len(listed):
            entry = listed[page]
            uri = entry if isinstance(entry, str) else entry.get("uri")
        if uri is None:
            uri = f"lightmaps/page_{page:03d}.exr"
    return uri, ref.get("texCoord", 1)


def edge_distances_px(uvpx, bary):
    """Distance (pixels) from the point with barycentrics bary to each edge of the uv triangle."""
    p = bary @ uvpx
    d = []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        e = uvpx[b] - uvpx[a]
        ln = np.hypot(*e)
        if ln == 0:
            return np.zeros(3)
        d.append(abs(e[0] * (p[1] - uvpx[a][1]) - e[1] * (p[0] - uvpx[a][0])) / ln)
    return np.array(d)


def sample_texels(bake_dir, n, seed=1, margin=1.5, max_tries=200000):
    g = gltf_mini.Gltf(os.path.join(bake_dir, "scene.glb"))
    j = g.json
    prims = gltf_mini.triangles(g)
    pages, tris = {}, []
    for pi, p in enumerate(prims):
        ref = lightmap_ref(j, p)
        if ref is None:
            continue
        uri, tc = ref
        if tc not in p["uv"]:
            raise ValueError(f"primitive {p['mesh']}/{p['primitive']}: TEXCOORD_{tc} missing")
        if uri not in pages:
            pages[uri] = read_exr_rgb(os.path.join(bake_dir, uri))
        for t in range(len(p["world"])):
            tris.append((pi, t, uri, tc))
    if not tris:
        raise ValueError("no lightmapped primitive in scene.glb")
    world = np.array([prims[pi]["world"][t] for pi, t, _, _ in tris])
    cross = np.cross(world[:, 1] - world[:, 0], world[:, 2] - world[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    rng = np.random.default_rng(seed)
    cdf = np.cumsum(area) / area.sum()
    out, tries, normal_disagree = [], 0, 0
    while len(out) < n:
        tries += 1
        if tries > max_tries:
            raise RuntimeError(f"only {len(out)} texels found in {max_tries} tries")
        k = int(np.searchsorted(cdf, rng.random()))
        pi, t, uri, tc = tris[k]
        img = pages[uri]
        h, w, _ = img.shape
        uv = prims[pi]["uv"][tc][t]
        uvpx = uv * np.array([w, h])
        r1, r2 = rng.random(), rng.random()
        s = np.sqrt(r1)
        bary = np.array([1 - s, s * (1 - r2), s * r2])
        if edge_distances_px(uvpx, bary).min() < margin:
            continue
        p = bary @ world[k]
        nrm = cross[k] / np.linalg.norm(cross[k])
        if prims[pi]["normals"] is not None and np.dot(bary @ prims[pi]["normals"][t], nrm) < 0:
            normal_disagree += 1
        u, v = bary @ uv
        rgb = bilinear(img, u, v)
        out.append({"pos": p, "normal": nrm, "rgb": rgb, "lux": float(rgb @ REC709_Y), "uv": (u, v),
                    "uri": uri, "material": prims[pi]["material"], "triangle": k})
    stats = {"tries": tries, "triangles": len(tris), "normal_disagree": normal_disagree,
             "pages": {u: pages[u].shape[:2] for u in pages}}
    return out, stats


def main():
    ap = argparse.ArgumentParser(description="random lightmap texels of a bake, as CSV")
    ap.add_argument("bake_dir")
    ap.add_argument("-n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--margin", type=float, default=1.5, help="texels from the triangle's edges")
    a = ap.parse_args()
    texels, stats = sample_texels(a.bake_dir, a.n, a.seed, a.margin)
    w = csv.writer(sys.stdout)
    w.writerow(["x", "y", "z", "nx", "ny", "nz", "u", "v", "r", "g", "b", "lux"])
    for t in texels:
        w.writerow([*(f"{x:.9g}" for x in t["pos"]), *(f"{x:.9g}" for x in t["normal"]),
                    *(f"{x:.9g}" for x in t["uv"]), *(f"{x:.9g}" for x in t["rgb"]), f"{t['lux']:.9g}"])
    print(f"# {stats}", file=sys.stderr)


if __name__ == "__main__":
    main()
