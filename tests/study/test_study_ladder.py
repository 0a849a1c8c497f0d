"""Integration: tools/run_study runs a two-level h ladder of the water jet (h = W/6, W/12) through the launcher
and the real fluid_pfem; the table and the PNG exist, the columns are right, and the error of the stagnation
pressure (the wall traction probe) against rho v^2 / 2 falls with h. W/6 and W/12, not W/4 and W/8: a single W/4
run's time mean scatters by 0.7 % (standard deviation over four setups, 0.83-2.41 %), as much as the W/4-W/8
difference, while every W/12 run (0.61-0.81 %) is below every W/6 run (1.14-1.53 %) (docs/accuracy.md "Jet: the
wall traction probe"). About 47 s of CPU."""

import json
import os
import subprocess
import sys
import unittest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(os.environ.get("PFSI_TEST_OUT", os.path.join(REPO, "out", "tests")), "study_ladder")


class StudyLadder(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.result = subprocess.run([sys.executable, os.path.join(REPO, "tools", "run_study"), "accuracy",
                                     os.path.join(REPO, "cases", "study_water_jet.json"),
                                     "--levels", "0.016666666666666666,0.008333333333333333", "--out", OUT],
                                    capture_output=True, text=True, timeout=400)
        cls.study = None
        if cls.result.returncode == 0:
            with open(os.path.join(OUT, "accuracy.json")) as f:
                cls.study = json.load(f)

    def testRunsTheLadderAndWritesTheTableAndPlot(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        with open(os.path.join(OUT, "accuracy.md")) as f:
            table = f.read()
        self.assertIn("| h | status | stagnation_pressure_steady | error | wall time (s) | CPU time (s) | steps | coupling iterations (mean) |", table)
        self.assertTrue(os.path.getsize(os.path.join(OUT, "accuracy.png")) > 1000)
        study = self.study
        self.assertEqual(study["exact"], 50000.0)
        coarse, fine = study["runs"]
        self.assertEqual([coarse["level"], fine["level"]], [0.1 / 6, 0.1 / 12])
        self.assertEqual([coarse["status"], fine["status"]], ["ok", "ok"])
        self.assertLess(coarse["error"], 0.10)
        self.assertLess(fine["error"], 0.10)
        self.assertGreater(fine["cpu_time_s"], coarse["cpu_time_s"])

    # The stagnation pressure is the wall probe's normal traction (a flush transducer: the wall particle's reaction
    # over its tributary length), time-averaged over 0.08 < t < 0.16 s of a 2 m jet (docs/accuracy.md "Jet: the wall
    # traction probe"). Measured 2026-12-17: 1.53 % at W/6, 0.78 % at W/12 (order 0.96); the full ladder W/4, W/6,
    # W/8, W/12 gives 1.81 / 1.53 / 0.96 / 0.78 % (order 0.82). The nodal-pressure probe of the same runs gives
    # 2.18 / 1.87 / 2.38 / 0.97 % (W/4 to W/8: 2.18 -> 2.38 % would fail this check; W/6 to W/12 it fails in one of
    # the four setups, 0.31 -> 1.44 %), and the old 1 m jet averaged over 0.04 < t < 0.08 s 2.82 / 0.26 / 2.64 /
    # 2.72 %, which is why this check was skipped until then.
    def testStagnationPressureErrorFallsWithSpacing(self):
        coarse, fine = self.study["runs"]
        # the error must fall with h, at an observed order above 0.5
        self.assertLess(fine["error"], coarse["error"])
        self.assertGreater(self.study["observed_order"], 0.5)


if __name__ == "__main__":
    unittest.main()
