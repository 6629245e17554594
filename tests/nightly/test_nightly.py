"""The nightly regression's comparison logic, and the whole script once on a small building:
a deliberately slowed build and a wrong build must make it fail, an unchanged one must pass.

Run by ctest (tests/CMakeLists.txt) with RADIOSITY_BUILD set to the build folder."""

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import nightly  # noqa: E402

TOLERANCES = json.loads((HERE / "tolerances.json").read_text())["quick"]


def baseline():
    return nightly.Measurement(scene="b", wall_s=100.0, peak_rss_mib=500.0, elements=200000, top_level_links=90000,
                               rays_cast=3e8, converged=True, unshot_fraction=0.09,
                               lit_lux=[400.0 + 10 * i for i in range(40)], sealed_lux=[0.0, 0.0, 0.01],
                               convergence=[[0.0, 1.0], [50.0, 0.3], [100.0, 0.09]])


def failed(checks):
    return sorted(c.metric for c in checks if not c.ok)


class Comparison(unittest.TestCase):
    def test_an_unchanged_run_passes_every_check(self):
        checks = nightly.compare(baseline(), baseline(), TOLERANCES)
        self.assertGreaterEqual(len(checks), 10)
        self.assertEqual(failed(checks), [])

    def test_a_slowed_build_fails_on_wall_time_only(self):
        slow = baseline()
        slow.wall_s *= 2.0
        self.assertEqual(failed(nightly.compare(slow, baseline(), TOLERANCES)), ["wall_s"])

    def test_wall_time_is_read_against_the_machines_speed(self):
        base = baseline()
        base.reference_s = 1.0
        slower_machine = baseline()
        slower_machine.wall_s *= 2.5
        slower_machine.reference_s = 2.5
        self.assertEqual(failed(nightly.compare(slower_machine, base, TOLERANCES)), [])
        slowed_build = baseline()
        slowed_build.wall_s *= 2.5 * 2.0
        slowed_build.reference_s = 2.5
        self.assertEqual(failed(nightly.compare(slowed_build, base, TOLERANCES)), ["wall_s"])
        # A baseline without the reference falls back to the raw ratio.
        self.assertEqual(failed(nightly.compare(slower_machine, baseline(), TOLERANCES)), ["wall_s"])

    def test_the_reference_workload_takes_a_positive_time(self):
        self.assertGreater(nightly.machine_reference_s(2, repeats=1), 0.0)

    def test_a_faster_or_smaller_run_passes(self):
        fast = baseline()
        fast.wall_s *= 0.5
        fast.peak_rss_mib *= 0.8
        self.assertEqual(failed(nightly.compare(fast, baseline(), TOLERANCES)), [])

    def test_more_memory_or_more_rays_fails(self):
        big = baseline()
        big.peak_rss_mib *= 1.3
        big.rays_cast *= 1.2
        self.assertEqual(failed(nightly.compare(big, baseline(), TOLERANCES)), ["peak_rss_mib", "rays_cast"])

    def test_a_wrong_answer_fails_on_the_illuminance(self):
        wrong = baseline()
        wrong.lit_lux = [v * 1.05 for v in wrong.lit_lux]
        self.assertEqual(failed(nightly.compare(wrong, baseline(), TOLERANCES)),
                         ["lit-room lux (rms)", "lit-room lux (worst)"])

    def test_one_bad_point_fails_the_worst_check(self):
        wrong = baseline()
        wrong.lit_lux[7] *= 1.2
        self.assertIn("lit-room lux (worst)", failed(nightly.compare(wrong, baseline(), TOLERANCES)))

    def test_a_different_mesh_fails_on_the_counts(self):
        other = baseline()
        other.elements = int(other.elements * 1.05)
        other.top_level_links = int(other.top_level_links * 0.9)
        self.assertEqual(failed(nightly.compare(other, baseline(), TOLERANCES)), ["elements", "top_level_links"])

    def test_light_in_a_sealed_room_is_a_leak(self):
        leaky = baseline()
        leaky.sealed_lux = [0.0, 5.0, 0.0]  # 1% of the lit mean
        self.assertEqual(failed(nightly.compare(leaky, baseline(), TOLERANCES)), ["sealed-room lux / lit mean"])

    def test_nan_or_missing_points_fail(self):
        bad = baseline()
        bad.lit_lux[3] = math.nan
        self.assertIn("finite, non-negative lux", failed(nightly.compare(bad, baseline(), TOLERANCES)))
        short = baseline()
        short.lit_lux = short.lit_lux[:-1]
        self.assertIn("lit-room lux (rms)", failed(nightly.compare(short, baseline(), TOLERANCES)))

    def test_an_unconverged_bake_fails(self):
        stopped = baseline()
        stopped.converged = False
        self.assertEqual(failed(nightly.compare(stopped, baseline(), TOLERANCES)), ["converged"])

    def test_the_plot_is_an_svg_with_one_line_per_series(self):
        svg = nightly.residual_svg([("this run", baseline().convergence), ("baseline", [[0, 1.0], [80, 0.1]])], "t")
        self.assertTrue(svg.startswith("<svg"))
        self.assertEqual(svg.count("<polyline"), 2)


class WholeScript(unittest.TestCase):
    """tests/nightly/run on the smallest generated building, against a baseline it makes itself."""

    def setUp(self):
        if not os.environ.get("RADIOSITY_BUILD"):
            # Skipped by hand; under CI=true a skip would let the regression pass unseen.
            if os.environ.get("CI") == "true":
                self.fail("CI=true and RADIOSITY_BUILD (the build folder) is not set")
            self.skipTest("RADIOSITY_BUILD names the build folder")
        self.build = Path(os.environ["RADIOSITY_BUILD"])
        self.tmp = Path(tempfile.mkdtemp(prefix="radiosity-nightly-test-"))
        self.scenes = self.tmp / "scenes.json"
        self.scenes.write_text(json.dumps([{"name": "small", "seed": 3, "triangles": 2000,
                                            "spec": {"residual": 0.2, "oracle_tolerance": 0.01, "passes": 1,
                                                     "threads": 2, "checkpoint_interval_s": 0}}]))
        self.baseline = self.tmp / "baseline.json"

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def run_script(self, *extra, radiosity=None):
        command = [sys.executable, str(HERE / "run"), "--quick", "--build", str(self.build), "--out",
                   str(self.tmp / "out"), "--scenes", str(self.scenes), "--baseline", str(self.baseline)]
        if radiosity:
            command += ["--radiosity", str(radiosity)]
        return subprocess.run(command + list(extra), capture_output=True, text=True)

    def wrapper(self, name, body):
        path = self.tmp / name
        path.write_text(f"#!/bin/sh\n{body}\n")
        path.chmod(0o755)
        return path

    def test_slowed_and_wrong_builds_fail_an_unchanged_one_passes(self):
        missing = self.run_script()
        self.assertEqual(missing.returncode, 2, missing.stderr)
        self.assertIn("no quick baseline for small", missing.stderr)

        made = self.run_script("--update-baseline")
        self.assertEqual(made.returncode, 0, made.stderr)
        stored = json.loads(self.baseline.read_text())["quick"]["small"]
        self.assertGreater(len(stored["lit_lux"]), 0)
        self.assertGreater(len(stored["sealed_lux"]), 0)
        self.assertGreater(min(stored["lit_lux"]), 0.0)
        # The test keeps the time check for the slowed build only: the bakes here are a few
        # seconds, and the machine's noise alone can move one by half.
        data = json.loads(self.baseline.read_text())
        data["quick"]["small"]["wall_s"] = max(stored["wall_s"], 1.0) * 1.4
        self.baseline.write_text(json.dumps(data))

        same = self.run_script()
        self.assertEqual(same.returncode, 0, same.stdout + same.stderr)
        self.assertIn("pass", same.stdout)
        self.assertTrue((self.tmp / "out" / "report.md").exists())
        self.assertTrue((self.tmp / "out" / "residual_small.svg").exists())

        real = self.build / "service" / "radiosity"
        slowed = self.wrapper("slow-radiosity", f'sleep {max(stored["wall_s"], 1.0) * 2 + 4}; exec "{real}" "$@"')
        slow = self.run_script(radiosity=slowed)
        self.assertEqual(slow.returncode, 1, slow.stdout + slow.stderr)
        self.assertIn("REGRESSION small wall_s", slow.stderr)

        # A wrong build: the same program, but its answer differs (it stops at residual 0.6, with
        # less of the interreflected light).
        wrong_spec = self.wrapper("wrong-radiosity", f'exec "{real}" "$@" --residual 0.6')
        wrong = self.run_script(radiosity=wrong_spec)
        self.assertEqual(wrong.returncode, 1, wrong.stdout + wrong.stderr)
        self.assertIn("REGRESSION small", wrong.stderr)
        self.assertIn("REGRESSION", (self.tmp / "out" / "report.md").read_text())


if __name__ == "__main__":
    unittest.main()
