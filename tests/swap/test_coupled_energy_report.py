"""tools/coupled_report.py's coupled energy and interface-work metrics on hand-made histories (closed forms)."""

import sys
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
import coupled_report as cr  # noqa: E402


class CoupledEnergyReport(unittest.TestCase):
    def history(self, balance, interface, solid_k, internal, plastic):
        return {"time": [0.1 * (i + 1) for i in range(len(balance))], "fluid_energy_balance": balance,
                "fluid_work_on_interface": interface, "solid_kinetic_energy": solid_k, "internal_energy": internal,
                "plastic_dissipation": plastic}

    def test_energy_passed_to_the_structure_and_held_there_is_conserved(self):
        # The fluid (balance constant at 10 J/m) hands 0, 2, 5 J/m to the structure, which holds it as kinetic,
        # elastic and plastic energy: E_c stays at 10, no drift, ratio 1.
        h = self.history([10, 10, 10], [0, 2, 5], [0, 1, 2], [0, 1, 1], [0, 0, 2])
        m = cr.energy_metrics(h, {"energy_initial": 10.0, "energy_scale": 10.0})
        self.assertEqual(m["coupled_energy_initial"], 10.0)
        self.assertAlmostEqual(m["coupled_energy_max_rise"], 0.0)
        self.assertAlmostEqual(m["coupled_energy_drift"], 0.0)
        self.assertAlmostEqual(m["coupled_energy_final_ratio"], 1.0)

    def test_rise_and_loss_are_relative_to_the_scale(self):
        # Gravity case: K(0) = 0, the potential range gives the scale 4; E_c = -1, +0.5, -2 J/m.
        h = self.history([-1, 0.5, -1], [0, 0, 1], [0, 0, 0], [0, 0, 0], [0, 0, 0])
        m = cr.energy_metrics(h, {"energy_initial": 0.0, "energy_scale": 4.0})
        self.assertAlmostEqual(m["coupled_energy_max_rise"], 0.125)
        self.assertAlmostEqual(m["coupled_energy_drift"], 0.5)
        self.assertAlmostEqual(m["coupled_energy_final_ratio"], 0.5)

    def test_no_metrics_without_the_columns_or_the_fluid_energy(self):
        h = self.history([1], [0], [0], [0], [0])
        self.assertEqual(cr.energy_metrics(h, {}), {})
        del h["plastic_dissipation"]
        self.assertEqual(cr.energy_metrics(h, {"energy_initial": 1.0, "energy_scale": 1.0}), {})

    def test_interface_work_alpha_recovers_the_structures_load_weight(self):
        # W_s = (1 - a) W_c + a W_prev with a = 0.4444: the metric returns a.
        a, wc, wp = 0.8 / 1.8, 0.581, -0.419
        summary = {"metrics": {"interface_work": wc, "interface_work_previous_load": wp,
                               "solid_external_work_final": (1 - a) * wc + a * wp}}
        m = cr.report(summary, {"time": []}, [])
        self.assertAlmostEqual(m["interface_work_alpha_f"], a, places=12)
        self.assertGreater(m["interface_work_mismatch"], 0.7)  # a structure that does not say its weight: a = 0

    def test_mismatch_compares_like_with_like_and_the_defect_is_booked(self):
        # The structure reports its weight: the coupler's count of the applied load's work matches W_s, and the
        # difference from the fluid's work is the interface defect, (W_s - W_c) / max(|W_c|, |W_s|) here.
        a, wc, wp = 0.8 / 1.8, 0.581, -0.419
        ws = (1 - a) * wc + a * wp
        summary = {"metrics": {"interface_work": wc, "interface_work_previous_load": wp,
                               "solid_external_work_final": ws, "solid_coupling_load_alpha": a}}
        m = cr.report(summary, {"time": []}, [])
        self.assertAlmostEqual(m["interface_work_structure_load"], ws, places=14)
        self.assertLess(m["interface_work_mismatch"], 1e-14)
        self.assertAlmostEqual(m["interface_energy_defect"], (ws - wc) / wc, places=14)
        summary["metrics"]["solid_coupling_load_alpha"] = 0.0  # a wrong weight shows
        self.assertGreater(cr.report(summary, {"time": []}, [])["interface_work_mismatch"], 0.7)


class PermanentValue(unittest.TestCase):
    def test_mean_of_the_elastic_vibration_after_plastic_flow_stops(self):
        # u = -0.08 + 0.002 cos(2 pi t / T) once the plastic dissipation has stopped growing at t = 5 (T = 2): the
        # window is [5, 12], 3.5 periods; the time-weighted mean is -0.08 (to the trapezoid rule's error), the
        # amplitude 0.002.
        import math
        times = [0.01 * i for i in range(1201)]
        values = [(-0.016 * t) if t < 5 else -0.08 + 0.002 * math.cos(2 * math.pi * (t - 5) / 2) for t in times]
        plastic = [min(t, 5.0) for t in times]
        m = cr.permanent(times, values, plastic)
        self.assertTrue(m["reached"])
        self.assertAlmostEqual(m["from"], 5.0, places=9)
        self.assertAlmostEqual(m[""], -0.08, delta=1e-5)
        self.assertAlmostEqual(m["amplitude"], 0.002, delta=1e-6)
        self.assertEqual(m["cycles"], 3.5)

    def test_not_reached_while_the_panel_still_deforms(self):
        times = [0.01 * i for i in range(501)]
        values = [-0.016 * t for t in times]
        self.assertEqual(cr.permanent(times, values, [t for t in times]), {"reached": False})
        summary = {"metrics": {}}
        m = cr.report(summary, {"time": times, "u": values, "plastic_dissipation": list(times)}, [], ["u"])
        self.assertEqual(m["u_permanent_reached"], False)
        self.assertNotIn("u_permanent", m)


if __name__ == "__main__":
    unittest.main()
