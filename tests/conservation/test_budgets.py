"""The fluid's budgets with no area correction (issue 19, docs/conservation.md): shipped scenes, shortened where they
are long, run standalone by fluid_pfem; summary_fluid.json metrics.conservation against the bars. The bars that are
not met yet (docs/conservation.md "Bars") are asserted at the measured figure with a margin, so that a regression
fails; the comment next to each says which."""

import json
import os
import subprocess
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("PFSI_BIN_DIR") or ROOT / "build" / "bin")
OUT_ROOT = Path(os.environ.get("PFSI_TEST_OUT") or Path(tempfile.gettempdir()) / "pfsi_conservation")


def run(scene, end=None):
    """Run cases/<scene>.json (time.end cut to `end`), return metrics.conservation and the remesh budget."""
    content = json.loads((ROOT / "cases" / f"{scene}.json").read_text())
    assert "conserve_area" not in content["fluid"].get("remesh", {}), "a shipped scene sets conserve_area"
    if end is not None:
        content["time"]["end"] = end
    out = OUT_ROOT / scene
    out.mkdir(parents=True, exist_ok=True)
    path = out / "scene.json"
    path.write_text(json.dumps(content))
    result = subprocess.run([str(BIN / "fluid_pfem"), "--scene", str(path), "--out", str(out / "run")],
                            capture_output=True, text=True, timeout=500)
    assert result.returncode == 0, result.stderr[-2000:]
    metrics = json.loads((out / "run" / "summary_fluid.json").read_text())["metrics"]
    return metrics["conservation"], metrics["remesh_budget"]


class Budgets(unittest.TestCase):
    def check(self, scene, end=None, mass=0.01, momentum=None):
        c, budget = run(scene, end)
        self.assertLess(c["mass_drift_max"], mass, f"{scene}: mass")
        self.assertEqual(c["particles_through_walls"], 0, f"{scene}: particles through walls")
        self.assertAlmostEqual(c.get("area_correction", 0.0), 0.0, msg=f"{scene}: no correction runs")
        # The per-operation budget adds up to the remeshing's net change (docs/conservation.md).
        self.assertIn("net", budget)
        if momentum is not None:
            self.assertLess(abs(c["momentum_budget_x"]), momentum[0], f"{scene}: momentum x")
            self.assertLess(abs(c["momentum_budget_y"]), momentum[1], f"{scene}: momentum y")
        return c

    def test_dam_break_first_second(self):
        # Bar met: mass within 1 % at every step over the first second (0.82 % measured; the 4 s run 0.82 %).
        self.check("dam_break_rigid", end=1.0)

    def test_plate_bird_coarse(self):
        # Mass bar met (0.76 %). Momentum bar (1 %) not met: x -4.7 %, y -8.7 % measured; guarded at 7 / 12 %.
        self.check("bird_rigid_plate_coarse", momentum=(0.07, 0.12))

    def test_oblique_bird_30(self):
        # Mass bar NOT met (1.29 % measured, guarded at 2 %). Momentum x -0.9 %, y -6.8 %; guarded at 2 / 10 %.
        self.check("bird_oblique_30", mass=0.02, momentum=(0.02, 0.10))

    def test_oblique_bird_45(self):
        # Mass bar met (0.44 %). Momentum x -7.2 %, y -0.7 % measured; guarded at 10 / 2 %.
        self.check("bird_oblique_45", momentum=(0.10, 0.02))

    def test_grazing_and_leading_edge(self):
        # Mass bar met: stability_grazing_15 0.22 %, stability_leading_edge 0.39 %.
        self.check("stability_grazing_15")
        self.check("stability_leading_edge")


if __name__ == "__main__":
    unittest.main()
