"""integration.fluid_budgets: a short real standalone fluid_pfem run through the launcher (the rigid dam break to
0.05 s, with and without remesh.conserve_area) carries the fluid's raw budgets (docs/fluid.md "Budgets"):
summary.json metrics.conservation with every member, finite and raw (area_created_by_remeshing is the remeshing's
own change, before the correction), the history columns wall_force_x/_y = the sum of the walls' own columns,
and the launcher's "pfsi: conservation:" line."""
import csv
import json
import math
import os
import subprocess
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("PFSI_BIN_DIR", ROOT / "build" / "bin"))
OUT = Path(os.environ.get("PFSI_TEST_OUT") or Path(tempfile.gettempdir()) / "pfsi_integration") / "fluid_budgets"
KEYS = ("mass_drift_max", "area_created_by_remeshing", "momentum_budget_x", "momentum_budget_y", "energy_budget",
        "particles_through_walls", "area_correction", "integration")


def run(name, conserve):
    scene = json.loads((ROOT / "cases" / "dam_break_rigid.json").read_text())
    scene["time"].update({"end": 0.05, "output_interval": 0.05})
    if conserve:   # the correction, documented as one (docs/conservation.md), on the untracked remeshing
        scene["fluid"]["remesh"]["conserve_area"] = True
        scene["fluid"]["remesh"]["track_boundary"] = False
    out = OUT / name
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"{name}.json"
    path.write_text(json.dumps(scene))
    result = subprocess.run(["/usr/bin/python3", str(ROOT / "tools" / "launcher.py"), str(path), "--out", str(out),
                             "--bin-dir", str(BIN), "--no-plots", "--force"], capture_output=True, text=True,
                            timeout=240)
    assert result.returncode == 0, result.stderr[-3000:]
    return out, result.stderr


class FluidBudgets(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out, cls.stderr = run("conserve", True)
        cls.raw_out, _ = run("raw", False)

    def conservation(self, out):
        summary = json.loads((out / "summary.json").read_text())
        fluid = json.loads((out / "summary_fluid.json").read_text())
        self.assertEqual(summary["metrics"]["conservation"], fluid["metrics"]["conservation"])
        return summary["metrics"]["conservation"]

    def test_summary_carries_the_conservation_block(self):
        c = self.conservation(self.out)
        for key in KEYS:
            self.assertIn(key, c)
        for key in KEYS[:-1]:
            self.assertTrue(math.isfinite(c[key]), key)
        self.assertEqual(c["particles_through_walls"], 0)
        self.assertLess(c["area_correction"], 0)          # the correction ran and is reported, not hidden
        self.assertGreater(c["area_created_by_remeshing"], abs(c["area_correction"]) / 2)
        raw = self.conservation(self.raw_out)   # the shipped scene: no correction, the boundary tracked
        self.assertEqual(raw["area_correction"], 0)
        self.assertLess(raw["mass_drift_max"], 0.01)

    def test_the_launcher_prints_the_budgets(self):
        line = [l for l in self.stderr.splitlines() if l.startswith("pfsi: conservation:")]
        self.assertEqual(len(line), 1, self.stderr[-2000:])
        for words in ("mass drift max", "area created by remeshing", "momentum budget x", "energy budget",
                      "particles through walls 0"):
            self.assertIn(words, line[0])

    def test_wall_force_is_the_sum_of_the_walls(self):
        with open(self.out / "history_fluid.csv") as f:
            rows = list(csv.DictReader(f))
        self.assertGreater(len(rows), 10)
        for row in rows:
            for axis in "xy":
                self.assertAlmostEqual(float(row[f"wall_force_{axis}"]), float(row[f"tank_force_{axis}"]),
                                       delta=1e-9 * (1 + abs(float(row[f"tank_force_{axis}"]))))
        self.assertLess(float(rows[-1]["wall_force_y"]), 0)   # the water pushes the floor down


if __name__ == "__main__":
    unittest.main()
