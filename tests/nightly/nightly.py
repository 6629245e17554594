"""The nightly large-scene regression: what a run measures, how it is compared with the stored
baseline, and the Markdown report with its plot. `run` drives the programs; this module holds
the logic that decides pass or fail, so that a test can feed it a slowed or a wrong result;
and the generating and baking of a building that `run`, tests/bench/scaling and
tests/bench/store_budget share."""

import csv
import html
import json
import math
import multiprocessing
import os
import shutil
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

# The metrics a run records for each scene, and how each is compared with the baseline:
#   ratio:    measured / baseline must stay at or below the tolerance (memory, rays: larger is
#             the regression; smaller passes and is reported);
#   speed:    a ratio of times, first divided by how much slower the machine ran its reference
#             workload than when the baseline was recorded (machine_reference_s); the plain ratio
#             where either side has no reference;
#   relative: |measured - baseline| / baseline must stay at or below it (counts that a correct
#             build reproduces: the solve is deterministic for fixed options);
#   lux:      the calculation points' illuminance, rms and worst relative difference;
#   ceiling:  the measured value itself must stay at or below it (light in sealed rooms).
METRICS = {
    "wall_s": "speed",
    "peak_rss_mib": "ratio",
    "elements": "relative",
    "top_level_links": "relative",
    "rays_cast": "ratio",
}


@dataclass
class Measurement:
    """What one bake of one scene produced."""
    scene: str
    wall_s: float
    peak_rss_mib: float
    elements: int
    top_level_links: int
    rays_cast: float
    converged: bool
    unshot_fraction: float
    lit_lux: list
    sealed_lux: list
    convergence: list = field(default_factory=list)  # [(t_s, unshot_fraction)]
    # The machine's speed when this was measured: seconds of a fixed workload (machine_reference_s);
    # 0 where it was not measured.
    reference_s: float = 0.0

    def to_json(self):
        return dict(self.__dict__)

    @staticmethod
    def from_json(d):
        return Measurement(**d)


@dataclass
class Check:
    scene: str
    metric: str
    baseline: str
    measured: str
    limit: str
    ok: bool


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def lux_difference(measured, baseline):
    """rms and worst relative difference of two illuminance lists; the worst is taken over the
    points that get at least a tenth of the baseline mean (a dim point's ratio is noise)."""
    if len(measured) != len(baseline) or not baseline:
        return math.inf, math.inf
    mean = sum(baseline) / len(baseline)
    num = sum((m - b) ** 2 for m, b in zip(measured, baseline))
    den = sum(b * b for b in baseline)
    rms = math.sqrt(num / den) if den > 0 else (0.0 if num == 0 else math.inf)
    worst = 0.0
    for m, b in zip(measured, baseline):
        if b >= 0.1 * mean and b > 0:
            worst = max(worst, abs(m - b) / b)
    return rms, worst


def _reference_work(_):
    """A fixed CPU-bound job that uses none of the code under test (a slowed build cannot slow it)."""
    x, total = 1, 0.0
    for i in range(1, 1_000_000):
        x = (x * 1103515245 + 12345) % 2147483648
        total += math.sqrt(x) / i
    return total


def machine_reference_s(workers, repeats=3):
    """The median wall time of `workers` copies of _reference_work run side by side: the machine's
    speed for a bake on that many threads, slowed alike by a slower clock or by other tenants'
    steal. The nightly wall-time check divides by it (see compare)."""
    times = []
    with multiprocessing.get_context("fork").Pool(workers) as pool:
        for _ in range(repeats):
            start = time.monotonic()
            pool.map(_reference_work, range(workers))
            times.append(time.monotonic() - start)
    return sorted(times)[len(times) // 2]


def finite_lux(values):
    return all(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0 for v in values)


def compare(measured: Measurement, baseline: Measurement, tolerances: dict):
    """Every check of one scene's run against its baseline; the run regressed if any fails."""
    checks = []
    s = measured.scene

    def add(metric, base, value, limit, ok):
        checks.append(Check(s, metric, _fmt(base), _fmt(value), limit, bool(ok)))

    add("converged", True, measured.converged, "must be true", measured.converged)
    add("finite, non-negative lux", "yes", "yes" if finite_lux(measured.lit_lux + measured.sealed_lux) else "no",
        "must hold", finite_lux(measured.lit_lux + measured.sealed_lux))
    for metric, kind in METRICS.items():
        base, value, tol = getattr(baseline, metric), getattr(measured, metric), tolerances[metric]
        if kind == "speed" and measured.reference_s > 0 and baseline.reference_s > 0:
            speed = measured.reference_s / baseline.reference_s
            ratio = value / base / speed if base > 0 else math.inf
            add(metric, base, value, f"ratio <= {tol} on this machine's speed (is {ratio:.3f}: {value / base:.3f} "
                f"raw, the reference workload took {speed:.3f}x the baseline's)", ratio <= tol)
        elif kind in ("ratio", "speed"):
            ratio = value / base if base > 0 else math.inf
            add(metric, base, value, f"ratio <= {tol} (is {ratio:.3f})", ratio <= tol)
        else:
            rel = abs(value - base) / base if base > 0 else (0.0 if value == base else math.inf)
            add(metric, base, value, f"relative <= {tol} (is {rel:.4f})", rel <= tol)
    rms, worst = lux_difference(measured.lit_lux, baseline.lit_lux)
    mean = sum(baseline.lit_lux) / len(baseline.lit_lux) if baseline.lit_lux else math.nan
    add("lit-room lux (rms)", f"{len(baseline.lit_lux)} points, mean {mean:.4g}", f"{rms:.4%}",
        f"<= {tolerances['lux_rms']:.2%}", rms <= tolerances["lux_rms"])
    add("lit-room lux (worst)", "", f"{worst:.4%}", f"<= {tolerances['lux_worst']:.2%}",
        worst <= tolerances["lux_worst"])
    lit_mean = sum(measured.lit_lux) / len(measured.lit_lux) if measured.lit_lux else 0.0
    leak = max(measured.sealed_lux, default=0.0) / lit_mean if lit_mean > 0 else math.inf
    add("sealed-room lux / lit mean", "", f"{leak:.3g}", f"<= {tolerances['sealed_share']:g}",
        leak <= tolerances["sealed_share"])
    return checks


def read_points_lux(csv_path: Path):
    """The last column of an illuminance CSV, one value per point after the header."""
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    return [float(r[-1]) for r in rows[1:] if r]


def residual_svg(series, title):
    """One plot of unshot fraction (log scale) against solve time, a polyline per named series."""
    width, height, left, right, top, bottom = 720, 420, 70, 170, 40, 50
    points = [(t, u) for _, curve in series for t, u in curve if u > 0]
    if not points:
        return f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}"></svg>\n'
    t_max = max(t for t, _ in points) or 1.0
    lo = math.floor(math.log10(min(u for _, u in points)))
    hi = math.ceil(math.log10(max(u for _, u in points)))
    hi = hi if hi > lo else lo + 1

    def x(t):
        return left + (width - left - right) * t / t_max

    def y(u):
        return top + (height - top - bottom) * (hi - math.log10(u)) / (hi - lo)

    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" '
           f'font-size="12">',
           f'<text x="{width / 2}" y="20" text-anchor="middle" font-size="14">{html.escape(title)}</text>',
           f'<rect x="{left}" y="{top}" width="{width - left - right}" height="{height - top - bottom}" '
           f'fill="none" stroke="#444"/>']
    for e in range(lo, hi + 1):
        out.append(f'<line x1="{left}" x2="{width - right}" y1="{y(10 ** e):.1f}" y2="{y(10 ** e):.1f}" '
                   f'stroke="#ddd"/><text x="{left - 6}" y="{y(10 ** e) + 4:.1f}" text-anchor="end">1e{e}</text>')
    for k in range(6):
        t = t_max * k / 5
        out.append(f'<text x="{x(t):.1f}" y="{height - bottom + 18}" text-anchor="middle">{t:.0f}</text>')
    out.append(f'<text x="{(left + width - right) / 2}" y="{height - 10}" text-anchor="middle">solve time (s)</text>')
    out.append(f'<text x="16" y="{(top + height - bottom) / 2}" transform="rotate(-90 16 '
               f'{(top + height - bottom) / 2})" text-anchor="middle">unshot fraction</text>')
    for i, (name, curve) in enumerate(series):
        c = colours[i % len(colours)]
        pts = " ".join(f"{x(t):.1f},{y(u):.1f}" for t, u in curve if u > 0)
        out.append(f'<polyline points="{pts}" fill="none" stroke="{c}" stroke-width="2"/>')
        out.append(f'<line x1="{width - right + 10}" x2="{width - right + 30}" y1="{top + 16 * i + 8}" '
                   f'y2="{top + 16 * i + 8}" stroke="{c}" stroke-width="2"/><text x="{width - right + 35}" '
                   f'y="{top + 16 * i + 12}">{html.escape(name)}</text>')
    out.append("</svg>\n")
    return "\n".join(out)


def report_markdown(mode, checks, measurements, baselines, plots, notes):
    regressed = [c for c in checks if not c.ok]
    lines = [f"# Nightly regression ({mode})", "",
             f"**{'REGRESSION' if regressed else 'PASS'}**: {len(checks) - len(regressed)} of {len(checks)} checks "
             "passed.", ""]
    lines += notes + [""] if notes else []
    lines += ["| scene | metric | baseline | measured | limit | verdict |", "|---|---|---:|---:|---|---|"]
    for c in checks:
        lines.append(f"| {c.scene} | {c.metric} | {c.baseline} | {c.measured} | {c.limit} | "
                     f"{'ok' if c.ok else '**REGRESSION**'} |")
    lines.append("")
    for m in measurements:
        b = baselines.get(m.scene)
        lines.append(f"## {m.scene}")
        lines.append("")
        lines.append(f"- wall time {m.wall_s:.1f} s, peak RSS {m.peak_rss_mib:.0f} MiB (measured from outside the "
                     f"process), {m.elements} elements, {m.top_level_links} top-level links, "
                     f"{m.rays_cast / 1e6:.1f} M rays, unshot {m.unshot_fraction:.4f}; the machine's reference "
                     f"workload {m.reference_s:.2f} s")
        if b:
            lines.append(f"- baseline: {b.wall_s:.1f} s, {b.peak_rss_mib:.0f} MiB, {b.elements} elements, reference "
                         f"workload {b.reference_s:.2f} s")
        if m.scene in plots:
            lines.append(f"- residual against time: ![residual]({plots[m.scene]})")
        lines.append("")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------
# Generating and baking a building (tests/nightly/run, tests/bench/scaling, tests/bench/store_budget).

class RunError(Exception):
    pass


def run_checked(command, what):
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["(no output)"]
        raise RunError(f"{what} failed (exit {done.returncode}): {tail[0]}")
    return done.stdout


def generate(generator, scene, folder):
    glb, lit = folder / f"{scene['name']}.glb", folder / f"{scene['name']}_points.csv"
    summary = run_checked([str(generator), "--seed", str(scene["seed"]), "--target-triangles",
                           str(scene["triangles"]), "--out", str(glb), "--points", str(lit)],
                          f"generate_building for {scene['name']}")
    sealed = folder / f"{scene['name']}_points_sealed.csv"
    lit_rows = lit.read_text().splitlines()
    sealed_rows = sealed.read_text().splitlines()[1:] if sealed.exists() else []
    # One points file for the bake: the lit rooms' points first, then the sealed rooms'.
    both = folder / f"{scene['name']}_all_points.csv"
    both.write_text("\n".join(lit_rows + sealed_rows) + "\n")
    return glb, both, len(lit_rows) - 1, summary.strip()


def bake(radiosity, glb, points, spec, out):
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    spec_file = out.parent / f"{out.name}_spec.json"
    spec_file.write_text(json.dumps(spec, indent=2))
    command = [str(radiosity), "bake", str(glb), "--out", str(out), "--config", str(spec_file), "--points",
               str(points)]
    start = time.monotonic()
    with open(out.parent / f"{out.name}.log", "w") as log:
        child = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(child.pid, 0)
    wall = time.monotonic() - start
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        tail = (out.parent / f"{out.name}.log").read_text().strip().splitlines()[-1:] or ["(no output)"]
        raise RunError(f"radiosity bake {glb.name} failed (exit {code}): {tail[0]}")
    return wall, usage.ru_maxrss / 1024.0  # ru_maxrss is in KiB on Linux


def measure(scene, glb, points, lit_count, radiosity, out):
    workers = int(scene["spec"].get("threads", os.cpu_count() or 1))
    before = machine_reference_s(workers)
    wall, peak = bake(radiosity, glb, points, scene["spec"], out)
    reference = (before + machine_reference_s(workers)) / 2.0
    report = json.loads((out / "report.json").read_text())
    lux = read_points_lux(out / "illuminance.csv")
    result = report["result"]
    return Measurement(
        scene=scene["name"], wall_s=wall, peak_rss_mib=peak, elements=result["elements"],
        top_level_links=result["top_level_links"], rays_cast=float(result["rays_cast"]),
        converged=bool(result["converged"]), unshot_fraction=result["unshot_fraction"],
        lit_lux=lux[:lit_count], sealed_lux=lux[lit_count:],
        convergence=[[r["t_s"], r["unshot_fraction"]] for r in report.get("convergence", [])],
        reference_s=reference)
