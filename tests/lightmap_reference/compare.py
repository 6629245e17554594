#!/usr/bin/env python3
"""Lightmap texels and the point query against Radiance (an independent renderer).

  compare.py --radiosity BIN --scene SCENE.gltf --work DIR [bounds]   bakes SCENE into DIR/bake
  compare.py --radiosity BIN --bake BAKE_DIR --work DIR [bounds]      uses a finished bake

1. samples N texels well inside their triangles (tests/tools/lightmap_texels.py): world
   position, face normal, the EXR page's bilinear value at TEXCOORD_1 (what an engine shows);
2. converts the bake's scene.glb into a Radiance scene (tests/tools/radiance_scene.py); the
   product's emitters also reflect, so a first, cheaper Radiance pass measures the irradiance on
   each emissive triangle and adds ρE/π to its radiance;
3. `rtrace -h -I` at each texel, offset along its normal by --offset, with many bounces and pure
   Monte Carlo ambient sampling (-aa 0: no irradiance cache to interpolate across the surface);
   lux = 179 × (0.2126 R + 0.7152 G + 0.0722 B);
4. `radiosity illuminance BAKE --points` at the same offset points;
5. with --noise (default on), a second Radiance run with other sampling settings (-ad, -dj):
   the reference is the two runs' mean and |A − B| / (A + B) its own noise;
6. prints median / 90th percentile / max of |texel − Radiance| / Radiance (points whose
   reference exceeds 1% of the largest), the point query against Radiance, texel against the
   query, overall and per orientation (floor, ceiling, walls, other; up = glTF +Y), and exits 1
   where a bound given on the command line is exceeded (2 on an error).
"""

import argparse
import csv
import io
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
import lightmap_texels  # noqa: E402
import radiance_scene  # noqa: E402

EFFICACY = 179.0
Y709 = np.array([0.2126, 0.7152, 0.0722])


def radiance_env(_scene_dir=None):
    return radiance_scene.radiance_env()


def rtrace(oct_dir, points, normals, opts, procs):
    """Irradiance (Radiance RGB, W/m²) at the points; returns (rgb (n,3), seconds)."""
    text = "".join(" ".join(f"{float(v):.10g}" for v in (*p, *n)) + "\n" for p, n in zip(points, normals))
    cmd = ["rtrace", "-h", "-I", *opts]
    if procs > 1:
        cmd += ["-n", str(procs)]
    cmd.append("scene.oct")
    t0 = time.monotonic()
    r = subprocess.run(cmd, input=text, cwd=oct_dir, env=radiance_env(oct_dir), capture_output=True, text=True)
    dt = time.monotonic() - t0
    if r.returncode != 0:
        raise RuntimeError("rtrace failed: " + r.stderr)
    vals = np.loadtxt(io.StringIO(r.stdout)).reshape(-1, 3)
    if len(vals) != len(points):
        raise RuntimeError(f"rtrace answered {len(vals)} of {len(points)} points: {r.stderr}")
    return vals, dt


def oconv(rad_dir):
    env = radiance_env(rad_dir)
    with open(os.path.join(rad_dir, "scene.oct"), "wb") as f:
        subprocess.run(["oconv", "scene.rad"], cwd=rad_dir, env=env, stdout=f, check=True)


def emitter_reflection(bake, rad_dir, info, offset, ab, ad, ds, procs, seed):
    """The product's emitters also reflect: measures the irradiance on each emissive triangle (a
    few points each) and reconverts the scene with ρE/π added to its radiance. Returns (info,
    the reflection's share of the emitted radiance, seconds or None when nothing emits)."""
    if not (info.emitters and any(np.any(e[3] > 0) for e in info.emitters)):
        return info, 0.0, None
    rng = np.random.default_rng(seed + 7)
    k = max(2, min(16, 512 // len(info.emitters)))
    ep, en, owner = [], [], []
    for idx, (tri, n, _, _, _) in enumerate(info.emitters):
        for _ in range(k):
            r1, r2 = rng.random(), rng.random()
            s = np.sqrt(r1)
            b = np.array([1 - s, s * (1 - r2), s * r2])
            ep.append(b @ tri + n * offset)
            en.append(n)
            owner.append(idx)
    e_opts = ["-ab", str(min(ab, 6)), "-ad", str(max(256, ad // 2)), "-aa", "0", "-lw", "1e-4",
              "-dj", "0.7", "-ds", repr(ds)]
    erg, dt = rtrace(rad_dir, np.array(ep), np.array(en), e_opts, procs)
    owner = np.array(owner)
    refl = []
    for idx, (_, _, _, rho, emit) in enumerate(info.emitters):
        e_mean = erg[owner == idx].mean(axis=0)
        refl.append(rho * e_mean / np.pi)
    refl = np.array(refl)
    emit_l = np.array([e[4] for e in info.emitters]) / EFFICACY
    share = float(np.mean((refl @ Y709) / np.maximum(emit_l @ Y709, 1e-300)))
    info = radiance_scene.convert(os.path.join(bake, "scene.glb"), rad_dir, emitter_reflection=refl)
    oconv(rad_dir)
    return info, share, dt


def stats(a, ref, mask):
    e = np.abs(a[mask] - ref[mask]) / ref[mask]
    if len(e) == 0:
        return {"n": 0, "median": float("nan"), "p90": float("nan"), "max": float("nan"), "mean_signed": float("nan")}
    return {"n": int(len(e)), "median": float(np.median(e)), "p90": float(np.percentile(e, 90)),
            "max": float(e.max()), "mean_signed": float(np.mean((a[mask] - ref[mask]) / ref[mask]))}


def orientation(normals):
    up = normals[:, 1]
    cls = np.full(len(normals), "other", dtype=object)
    cls[up > 0.9] = "floor"
    cls[up < -0.9] = "ceiling"
    cls[np.abs(up) < 0.1] = "walls"
    return cls


def main():
    ap = argparse.ArgumentParser(description="lightmap texels and the point query against Radiance")
    ap.add_argument("--radiosity", required=True, help="the radiosity program")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--scene", help="bake this scene (default options) into WORK/bake")
    src.add_argument("--bake", help="a finished bake folder")
    ap.add_argument("--work", required=True, help="scratch folder (created)")
    ap.add_argument("--bake-args", default="", help="extra arguments for radiosity bake (one string)")
    ap.add_argument("-n", "--texels", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--margin", type=float, default=1.5, help="texels from the triangle's edges")
    ap.add_argument("--offset", type=float, default=None,
                    help="measurement offset along the normal, m (default 2e-4 × scene diagonal)")
    ap.add_argument("--ab", type=int, default=12)
    ap.add_argument("--ad", type=int, default=1024)
    ap.add_argument("--lw", type=float, default=1e-5)
    ap.add_argument("--ds", type=float, default=0.05)
    ap.add_argument("--procs", type=int, default=0, help="rtrace -n (0: every core)")
    ap.add_argument("--no-noise", action="store_true", help="skip the second Radiance run")
    ap.add_argument("--max-median", type=float)
    ap.add_argument("--max-p90", type=float)
    ap.add_argument("--max-worst", type=float)
    ap.add_argument("--max-vs-query", type=float, help="bound on the median |texel − query| / query")
    ap.add_argument("--max-query-median", type=float, help="bound on the point query's median against Radiance")
    ap.add_argument("--max-noise-p90", type=float, help="refuse a reference noisier than this (p90)")
    a = ap.parse_args()

    os.makedirs(a.work, exist_ok=True)
    if a.procs <= 0:
        a.procs = os.cpu_count() or 1
    timings = {}
    if a.scene:
        bake = os.path.join(a.work, "bake")
        shutil.rmtree(bake, ignore_errors=True)
        t0 = time.monotonic()
        b = subprocess.run([a.radiosity, "bake", a.scene, "--out", bake, *a.bake_args.split()],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if b.returncode != 0:
            raise RuntimeError(f"radiosity bake exited {b.returncode}: " + b.stderr[-2000:])
        timings["bake_s"] = time.monotonic() - t0
    else:
        bake = a.bake

    # Candidates: 5 × N texels; many lie where no light goes (the back of a double-sided
    # room's walls, the floor under a closed box), so a cheap one-bounce Radiance pass keeps the
    # first N that receive over 1% of the brightest candidate's light.
    texels, tstats = lightmap_texels.sample_texels(bake, 5 * a.texels, a.seed, a.margin)
    rad_dir = os.path.join(a.work, "radiance")
    shutil.rmtree(rad_dir, ignore_errors=True)
    info = radiance_scene.convert(os.path.join(bake, "scene.glb"), rad_dir)
    oconv(rad_dir)
    pos = np.array([t["pos"] for t in texels])
    nrm = np.array([t["normal"] for t in texels])
    allp = np.concatenate([t.reshape(-1, 3) for t, *_ in info.emitters] + [pos])
    diag = float(np.linalg.norm(allp.max(0) - allp.min(0)))
    offset = a.offset if a.offset is not None else 2e-4 * diag
    pre, timings["radiance_prepass_s"] = rtrace(rad_dir, pos + nrm * offset, nrm,
                                                ["-ab", "1", "-ad", "64", "-aa", "0", "-dj", "0.7", "-ds",
                                                 repr(a.ds)], a.procs)
    pre = pre @ Y709
    lit = np.flatnonzero(pre > 0.01 * pre.max())[: a.texels]
    tstats["candidates"] = len(texels)
    tstats["candidates_lit"] = int((pre > 0.01 * pre.max()).sum())
    texels = [texels[i] for i in lit]
    pos, nrm = pos[lit], nrm[lit]
    texel_lux = np.array([t["lux"] for t in texels])
    main_opts = ["-ab", str(a.ab), "-ad", str(a.ad), "-aa", "0", "-lw", repr(a.lw), "-dj", "0.7",
                 "-ds", repr(a.ds), "-dc", "1", "-dt", "0", "-st", "0"]

    info, share, dt = emitter_reflection(bake, rad_dir, info, offset, a.ab, a.ad, a.ds, a.procs, a.seed)
    if dt is not None:
        timings["radiance_emitters_s"] = dt

    pts = pos + nrm * offset
    rgb_a, timings["radiance_s"] = rtrace(rad_dir, pts, nrm, main_opts, a.procs)
    lux_a = EFFICACY * rgb_a @ Y709
    lux_b = None
    if not a.no_noise:
        opts_b = list(main_opts)
        opts_b[opts_b.index("-ad") + 1] = str(int(a.ad * 1.25) + 1)
        opts_b[opts_b.index("-dj") + 1] = "0.6"
        rgb_b, timings["radiance_noise_run_s"] = rtrace(rad_dir, pts, nrm, opts_b, a.procs)
        lux_b = EFFICACY * rgb_b @ Y709
        ref = 0.5 * (lux_a + lux_b)
    else:
        ref = lux_a

    # The product's point query at the same points.
    qcsv = os.path.join(a.work, "points.csv")
    with open(qcsv, "w") as f:
        f.write("x,y,z,nx,ny,nz\n")
        for p, n in zip(pts, nrm):
            f.write(",".join(f"{v:.9g}" for v in (*p, *n)) + "\n")
    t0 = time.monotonic()
    q = subprocess.run([a.radiosity, "illuminance", bake, "--points", qcsv], check=True, capture_output=True,
                       text=True)
    timings["query_s"] = time.monotonic() - t0
    rows = list(csv.DictReader(io.StringIO(q.stdout)))
    query = np.array([float(r["lux"]) for r in rows])
    if len(query) != len(pts):
        raise RuntimeError(f"the point query answered {len(query)} of {len(pts)} points")

    cls = orientation(nrm)
    mask = ref > 0.01 * ref.max()
    report = {"scene": a.scene or a.bake, "texels": len(texels), "used": int(mask.sum()), "offset_m": offset,
              "radiance": " ".join(main_opts), "emitter_reflection_share": share, "sampling": tstats,
              "converted": {"triangles": info.triangles, "double_sided_pairs": info.merged_pairs,
                            "single_sided": info.single_sided, "emissive": len(info.emitters),
                            "lights": info.lights},
              "timings_s": timings, "groups": {}}
    if lux_b is not None:
        noise = np.abs(lux_a - lux_b) / (lux_a + lux_b)
        report["reference_noise"] = {"median": float(np.median(noise[mask])), "p90": float(np.percentile(noise[mask], 90)),
                                     "max": float(noise[mask].max()),
                                     "run_a_vs_b_median": float(np.median(2 * noise[mask]))}
    for name in ["all", "floor", "ceiling", "walls", "other"]:
        m = mask if name == "all" else mask & (cls == name)
        report["groups"][name] = {"texel_vs_radiance": stats(texel_lux, ref, m),
                                  "query_vs_radiance": stats(query, ref, m),
                                  "texel_vs_query": stats(texel_lux, query, m & (query > 0))}

    with open(os.path.join(a.work, "points_compared.csv"), "w") as f:
        f.write("x,y,z,nx,ny,nz,orientation,texel_lux,query_lux,radiance_lux,radiance_a,radiance_b\n")
        for i in range(len(pts)):
            f.write(",".join([*(f"{v:.6g}" for v in (*pos[i], *nrm[i])), cls[i], f"{texel_lux[i]:.6g}",
                              f"{query[i]:.6g}", f"{ref[i]:.6g}", f"{lux_a[i]:.6g}",
                              f"{lux_b[i]:.6g}" if lux_b is not None else ""]) + "\n")
    with open(os.path.join(a.work, "report.json"), "w") as f:
        json.dump(report, f, indent=1)

    print(f"{report['scene']}: {len(texels)} texels, {mask.sum()} above 1% of the largest reference "
          f"({ref.max():.4g} lx); offset {offset:.3g} m; emitters' reflection adds {100 * share:.2f}% to their radiance")
    print(f"rtrace {' '.join(main_opts)}")
    print("timings: " + ", ".join(f"{k} {v:.1f}" for k, v in timings.items()))
    if lux_b is not None:
        rn = report["reference_noise"]
        print(f"Radiance noise (|A-B|/(A+B), the mean's own): median {100 * rn['median']:.2f}%  p90 "
              f"{100 * rn['p90']:.2f}%  max {100 * rn['max']:.2f}%")
    print(f"{'group':8} {'n':>4} | {'texel vs Radiance':^26} | {'query vs Radiance':^26} | {'texel vs query':^26}")
    print(f"{'':8} {'':>4} | {'median   p90    max  bias':^26} | {'median   p90    max  bias':^26} | "
          f"{'median   p90    max  bias':^26}")
    for name, g in report["groups"].items():
        cells = []
        for key in ("texel_vs_radiance", "query_vs_radiance", "texel_vs_query"):
            s = g[key]
            cells.append(f"{100 * s['median']:5.2f}% {100 * s['p90']:5.2f}% {100 * s['max']:5.1f}% {100 * s['mean_signed']:+5.1f}%")
        print(f"{name:8} {g['texel_vs_radiance']['n']:>4} | " + " | ".join(cells))

    t = report["groups"]["all"]["texel_vs_radiance"]
    failures = []
    for bound, value, what in ((a.max_median, t["median"], "texel median"), (a.max_p90, t["p90"], "texel p90"),
                               (a.max_worst, t["max"], "texel worst"),
                               (a.max_vs_query, report["groups"]["all"]["texel_vs_query"]["median"],
                                "texel vs query median"),
                               (a.max_query_median, report["groups"]["all"]["query_vs_radiance"]["median"],
                                "query median"),
                               (a.max_noise_p90, report.get("reference_noise", {}).get("p90"), "Radiance noise p90")):
        if bound is not None and value is not None and not value <= bound:
            failures.append(f"{what} {100 * value:.2f}% > {100 * bound:.2f}%")
    if failures:
        print("FAIL: " + "; ".join(failures))
        return 1
    print("PASS" if any(b is not None for b in (a.max_median, a.max_p90, a.max_worst, a.max_vs_query,
                                               a.max_query_median, a.max_noise_p90)) else "(no bounds given)")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (RuntimeError, ValueError, OSError, subprocess.CalledProcessError) as e:
        print(f"compare.py: {e}", file=sys.stderr)
        sys.exit(2)
