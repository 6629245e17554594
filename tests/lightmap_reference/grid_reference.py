#!/usr/bin/env python3
"""A bake's calculation grids against Radiance (an independent renderer) at the same points.

  grid_reference.py --radiosity BIN --scene SCENE --work DIR [--max-mean 0.02] [--max-u0 0.03]
  grid_reference.py --bake BAKE_DIR --work DIR [bounds]

Reads report.json's lighting.grids (the points: origin + (i + 1/2) pu u + (j + 1/2) pv v, the
ones whose lux is not null), converts the bake's scene.glb to Radiance (tests/tools/
radiance_scene.py, the emitters' own reflection added as compare.py does), runs `rtrace -I` at
each point on the grid's normal twice with different sampling (the mean is the reference, their
difference its noise), and compares each grid's maintained mean (Radiance × the report's
maintenance factor) and its uniformity U0 = Emin / mean. Exits 1 past a bound, 2 on an error.
Horizontal and vertical grids only (a cylindrical grid is skipped).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import compare  # noqa: E402
import radiance_scene  # noqa: E402


def grid_points(g):
    o, u, v = (np.array(g[k], dtype=float) for k in ("origin", "u", "v"))
    pu, pv = g["spacing_m"]
    pts, vals = [], []
    for j in range(g["nv"]):
        for i in range(g["nu"]):
            lux = g["lux"][j * g["nu"] + i]
            if lux is None:
                continue
            pts.append(o + (i + 0.5) * pu * u + (j + 0.5) * pv * v)
            vals.append(lux)
    return np.array(pts), np.array(vals)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--radiosity", help="the radiosity program (with --scene)")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--scene", help="bake this scene (default options) into WORK/bake")
    src.add_argument("--bake", help="a finished bake folder")
    ap.add_argument("--work", required=True)
    ap.add_argument("--ab", type=int, default=12)
    ap.add_argument("--ad", type=int, default=2048)
    ap.add_argument("--lw", type=float, default=1e-5)
    ap.add_argument("--procs", type=int, default=0)
    ap.add_argument("--max-mean", type=float, help="bound on |mean - Radiance's| / Radiance's per grid")
    ap.add_argument("--max-u0", type=float, help="bound on |U0 - Radiance's U0| per grid")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    procs = a.procs or os.cpu_count() or 1
    if a.scene:
        if not a.radiosity:
            raise ValueError("--scene needs --radiosity")
        bake = os.path.join(a.work, "bake")
        shutil.rmtree(bake, ignore_errors=True)
        subprocess.run([a.radiosity, "bake", a.scene, "--out", bake], check=True, stdout=subprocess.DEVNULL)
    else:
        bake = a.bake
    report = json.load(open(os.path.join(bake, "report.json")))
    lighting = report["lighting"]
    mf = lighting["maintenance_factor"]
    rad_dir = os.path.join(a.work, "radiance")
    shutil.rmtree(rad_dir, ignore_errors=True)
    info = radiance_scene.convert(os.path.join(bake, "scene.glb"), rad_dir)
    compare.oconv(rad_dir)
    info, share, _ = compare.emitter_reflection(bake, rad_dir, info, 1e-3, a.ab, a.ad, 0.05, procs, 1)
    opts = ["-ab", str(a.ab), "-ad", str(a.ad), "-aa", "0", "-lw", repr(a.lw), "-dj", "0.7", "-ds", "0.05",
            "-dc", "1", "-dt", "0", "-st", "0"]
    opts_b = list(opts)
    opts_b[opts_b.index("-ad") + 1] = str(int(a.ad * 1.25) + 1)
    opts_b[opts_b.index("-dj") + 1] = "0.6"
    failures, rows = [], []
    for g in lighting["grids"]:
        if g["kind"] == "cylindrical":
            continue
        pts, ours = grid_points(g)
        nrm = np.tile(np.array(g["normal"], dtype=float), (len(pts), 1))
        t0 = time.monotonic()
        ra, _ = compare.rtrace(rad_dir, pts, nrm, opts, procs)
        rb, _ = compare.rtrace(rad_dir, pts, nrm, opts_b, procs)
        la, lb = compare.EFFICACY * ra @ compare.Y709, compare.EFFICACY * rb @ compare.Y709
        ref = mf * 0.5 * (la + lb)
        noise = np.abs(la - lb) / np.maximum(la + lb, 1e-300)
        mean_ref, mean_ours = ref.mean(), ours.mean()
        u0_ref, u0_ours = ref.min() / mean_ref, ours.min() / mean_ours
        row = {"grid": g["name"], "points": len(pts), "mean": mean_ours, "mean_radiance": mean_ref,
               "mean_error": (mean_ours - mean_ref) / mean_ref, "U0": u0_ours, "U0_radiance": u0_ref,
               "U0_difference": u0_ours - u0_ref, "radiance_noise_median": float(np.median(noise)),
               "radiance_s": time.monotonic() - t0}
        rows.append(row)
        with open(os.path.join(a.work, "grid_" + "".join(c if c.isalnum() else "_" for c in g["name"]) + ".csv"), "w") as f:
            f.write("x,y,z,lux,radiance_lux,radiance_a,radiance_b\n")
            for p, e, r, x, y in zip(pts, ours, ref, mf * la, mf * lb):
                f.write(",".join(f"{v:.6g}" for v in (*p, e, r, x, y)) + "\n")
        print(f"{g['name']}: {len(pts)} points; mean {mean_ours:.1f} lx against Radiance's {mean_ref:.1f} lx "
              f"({100 * row['mean_error']:+.2f}%); U0 {u0_ours:.3f} against {u0_ref:.3f} ({row['U0_difference']:+.3f}); "
              f"Radiance's two runs differ by {100 * row['radiance_noise_median']:.2f}% (median); {row['radiance_s']:.0f} s")
        if a.max_mean is not None and not abs(row["mean_error"]) <= a.max_mean:
            failures.append(f"{g['name']}: mean {100 * row['mean_error']:+.2f}% past {100 * a.max_mean:.1f}%")
        if a.max_u0 is not None and not abs(row["U0_difference"]) <= a.max_u0:
            failures.append(f"{g['name']}: U0 {row['U0_difference']:+.3f} past {a.max_u0:.3f}")
    with open(os.path.join(a.work, "grid_reference.json"), "w") as f:
        json.dump({"rtrace": " ".join(opts), "emitter_reflection_share": share, "grids": rows}, f, indent=1)
    if not rows:
        raise RuntimeError("the bake has no horizontal or vertical grid")
    if failures:
        print("FAIL: " + "; ".join(failures))
        return 1
    print("PASS" if a.max_mean is not None or a.max_u0 is not None else "(no bounds given)")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (RuntimeError, ValueError, OSError, KeyError, subprocess.CalledProcessError) as e:
        print(f"grid_reference.py: {e}", file=sys.stderr)
        sys.exit(2)
