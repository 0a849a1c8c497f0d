"""The stability suite's shared test (issue 6 item 3, cases/stability.md): run one cases/stability_*.json scene
through the launcher and assert exactly the issue's pass criteria on its summary.json and history.csv, using the
figures of tools/stability_report.py (analyse). Each test_<scene>.py names its scene."""

import json
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
import stability_report  # noqa: E402

OUT_ROOT = Path(os.environ.get("PFSI_TEST_OUT") or Path(tempfile.gettempdir()) / "pfsi_stability")


class StabilityCase(unittest.TestCase):
    scene = None  # cases/<scene>.json
    timeout = 300

    @classmethod
    def setUpClass(cls):
        cls.path = ROOT / "cases" / f"{cls.scene}.json"
        cls.content = json.loads(cls.path.read_text())
        cls.out = OUT_ROOT / cls.scene
        cls.out.mkdir(parents=True, exist_ok=True)
        cls.code, _ = stability_report.run_scene(cls.path, cls.out, os.environ.get("PFSI_BIN_DIR"), cls.timeout)
        cls.result = stability_report.analyse(cls.out, cls.content)

    def test_pass_criteria(self):
        r = self.result
        where = f"(run in {self.out}; dt cuts: {stability_report.cut_summary(r['dt_cuts'])})"
        with self.subTest("completes"):
            self.assertEqual(r["exit_code"], 0, f"{r['status']}: {r['message']} {where}")
            self.assertGreaterEqual(r["simulated_time_s"], float(self.content["time"]["end"]) * (1 - 1e-6), where)
        with self.subTest("dt cuts reported with a reason"):
            for cut in r["dt_cuts"]:
                self.assertTrue(cut.get("reason") and cut.get("process"), f"cut without reason: {cut}")
                self.assertLess(cut["dt_after"], cut["dt_before"], f"a cut must reduce dt: {cut}")
        with self.subTest("no NaN"):
            self.assertEqual(r["non_finite"], [], where)
        with self.subTest("no inverted element in an accepted state"):
            self.assertFalse(r["stopped_on_inverted"], where)
        with self.subTest("mass drift < 2 %"):
            self.assertIsNotNone(r["mass_drift_max"], "no fluid mass in the run's outputs")
            self.assertLess(r["mass_drift_max"], stability_report.MASS_DRIFT_MAX, where)
        with self.subTest("energy never above E0 by more than 1 %"):
            self.assertIsNotNone(r["energy_max_rise"], r["energy_source"])
            self.assertLessEqual(r["energy_max_rise"], stability_report.ENERGY_RISE_MAX,
                                 f"{r['energy_source']} {where}")
        if r["coupled"]:
            with self.subTest("coupling converged at every accepted step"):
                self.assertIs(r["coupling_converged_all"], True, where)
