"""Coupled regression suite (ctest -L regression): each stored reference (cases/*.reference.json) runs its coarse
scene through the launcher with the real fluid_pfem, solid_fem and coupler, and its metrics must stay within the
stored tolerances. The dam break against an elastic obstacle is also held to the published curves."""

import csv
import json
import math
import unittest
from pathlib import Path

import regression_cases as rc
import pfsi_testing
from pfsi_testing import OUT_ROOT

PUBLISHED = rc.CASES / "dam_break_elastic_obstacle_published.csv"
PUBLISHED_TOLERANCE = 0.20  # issue 5: peak value and time within 20 % of the published curves


def published_peaks():
    """{curve name: (peak value, peak time)} of the digitized published tip-displacement curves."""
    with open(PUBLISHED, newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0]
    peaks = {}
    for j, name in enumerate(names[1:], start=1):
        best = max(rows[1:], key=lambda r: abs(float(r[j])))
        peaks[name] = (float(best[j]), float(best[0]))
    return peaks


class CoupledRegression(unittest.TestCase):
    runs = {}

    @classmethod
    def run_reference(cls, name):
        if name not in cls.runs:
            reference = rc.load_reference(rc.CASES / f"{name}.reference.json")
            result, summary = rc.run_case(reference, OUT_ROOT / "regression" / name)
            cls.runs[name] = (reference, result, summary)
        return cls.runs[name]

    def test_every_reference_case_matches_its_stored_metrics(self):
        for path in rc.reference_files():
            name = path.name[:-len(".reference.json")]
            with self.subTest(case=name):
                reference, result, summary = self.run_reference(name)
                self.assertEqual(result.returncode, 0, result.stderr[-2000:])
                self.assertTrue(summary["coupling"]["converged_all"])
                print(f"{name}: " + ", ".join(f"{k} {summary['metrics'].get(k)}" for k in reference["metrics"]))
                failures = rc.compare(reference["metrics"], summary["metrics"])
                self.assertEqual(failures, [], "; ".join(failures))

    def test_structure_books_the_work_of_the_load_it_applies(self):
        """solid_fem's generalized-alpha applies the coupling load at t_{n+1-alpha_f} (solid_fem/TimeIntegrator.hpp):
        its external work (clamped base: no other load works) equals the coupler's count of that load's work,
        (1 - alpha_f) W_c + alpha_f W_prev, to round-off (bound 1e-9 relative; compared with W_c alone, as before,
        0.224 apart here), and the difference from the fluid's work is booked as interface_energy_defect."""
        _, result, summary = self.run_reference("dam_break_elastic_obstacle")
        self.assertEqual(result.returncode, 0, result.stderr[-2000:])
        metrics = summary["metrics"]
        coupler, solid = metrics["interface_work_structure_load"], metrics["solid_external_work_final"]
        print(f"interface work: fluid {metrics['interface_work']:.9g} J/m, load the structure applies "
              f"{coupler:.12g} J/m, structure {solid:.12g} J/m, alpha {metrics['solid_coupling_load_alpha']:.6g}, "
              f"defect {metrics['interface_energy_defect']:.4g} of the energy scale")
        self.assertAlmostEqual(metrics["solid_coupling_load_alpha"], 0.8 / 1.8, places=12)  # rho_inf 0.8
        self.assertGreater(abs(coupler), 1e-3)  # the water does work on the obstacle: the check is not 0 = 0
        self.assertLessEqual(abs(solid - coupler), 1e-9 * max(abs(coupler), abs(solid)))
        self.assertLessEqual(metrics["interface_work_mismatch"], 1e-9)
        defect = (solid - metrics["interface_work"]) / metrics["coupled_energy_scale"]
        self.assertAlmostEqual(metrics["interface_energy_defect"], defect, places=12)

    def test_dam_break_elastic_obstacle_peak_within_20_percent_of_published(self):
        _, result, summary = self.run_reference("dam_break_elastic_obstacle")
        self.assertEqual(result.returncode, 0, result.stderr[-2000:])
        peak = summary["metrics"]["obstacle_tip_ux_peak"]
        time = summary["metrics"]["obstacle_tip_ux_peak_time"]
        for name, (ref_peak, ref_time) in published_peaks().items():
            print(f"{name}: peak {ref_peak:.4f} m at {ref_time:.3f} s; pfsi {peak:.4f} m ({peak / ref_peak - 1:+.1%}) "
                  f"at {time:.3f} s ({time / ref_time - 1:+.1%})")
            self.assertLess(abs(peak / ref_peak - 1), PUBLISHED_TOLERANCE, name)
            self.assertLess(abs(time / ref_time - 1), PUBLISHED_TOLERANCE, name)


class LightGate(unittest.TestCase):
    """cases/light_gate.json to 0.02 s (20 steps) with each algorithm: added-mass ratio ~200."""

    def run_algorithm(self, algorithm, nonmatching=False):
        content = json.loads((rc.CASES / "light_gate.json").read_text())
        content["name"] = f"light_gate_{algorithm}" + ("_nonmatching" if nonmatching else "")
        content["time"]["end"] = 0.02
        content["coupling"]["algorithm"] = algorithm
        content["structure"]["mesh"]["file"] = str(rc.CASES / content["structure"]["mesh"]["file"])
        if nonmatching:  # 51 fluid wall particles on the 41 structure nodes
            content["coupling"]["mapping"] = "nonmatching"
            content["fluid"]["walls"][0]["spacing"] = 0.004
        folder = pfsi_testing.fresh_dir(f"regression/{content['name']}")
        result = pfsi_testing.run_launcher(pfsi_testing.write_scene(content, folder), folder / "run", timeout=300)
        summary = pfsi_testing.read_summary(folder / "run")
        summary["history"] = pfsi_testing.read_rows(folder / "run" / "history.csv")
        return result, summary

    def test_matching_and_nonmatching_interfaces_give_the_same_total_load_and_deflection(self):
        (rm, matching), (rn, nonmatching) = self.run_algorithm("iqn-ils"), self.run_algorithm("iqn-ils", True)
        self.assertEqual((rm.returncode, rn.returncode), (0, 0), rm.stderr[-1000:] + rn.stderr[-1000:])
        fm = [r["floor_force_y"] for r in matching["history"]]
        fn = [r["floor_force_y"] for r in nonmatching["history"]]
        self.assertEqual(len(fm), len(fn))
        force_gap = max(abs(a - b) for a, b in zip(fm, fn)) / max(abs(a) for a in fm)
        a = matching["metrics"]["solid_floor_centre_uy_peak"]
        b = nonmatching["metrics"]["solid_floor_centre_uy_peak"]
        print(f"total fluid force on the floor: largest gap {force_gap:.2%} of its peak; deflection {a:.6e} vs "
              f"{b:.6e} m ({abs(a - b) / abs(a):.1e} relative)")
        self.assertLess(force_gap, 0.02)
        self.assertLess(abs(a - b), 1e-3 * abs(a))

    def test_constant_relaxation_fails_where_aitken_and_iqn_ils_converge_to_the_same_answer(self):
        runs = {a: self.run_algorithm(a) for a in ("constant", "aitken", "iqn-ils")}
        for algorithm, (result, summary) in runs.items():
            c = summary["coupling"]
            print(f"{algorithm}: exit {result.returncode}, {summary['steps']} steps, iterations mean "
                  f"{c['iterations_mean']:.2f} max {c['iterations_max']}, rejected {c['rejected_steps']}, "
                  f"wall {summary['wall_time_s']:.1f} s")
        constant = runs["constant"][1]
        self.assertEqual(runs["constant"][0].returncode, 3)  # diverges at every dt down to dt_min
        self.assertEqual(constant["steps"], 0)
        for algorithm in ("aitken", "iqn-ils"):
            result, summary = runs[algorithm]
            self.assertEqual(result.returncode, 0, result.stderr[-2000:])
            self.assertTrue(summary["coupling"]["converged_all"])
            self.assertEqual(summary["coupling"]["rejected_steps"], 0)
        aitken, iqn = runs["aitken"][1], runs["iqn-ils"][1]
        self.assertLess(iqn["coupling"]["iterations_mean"], aitken["coupling"]["iterations_mean"])
        # Same fixed point: the mid-span deflections agree to the coupling tolerance (1e-6 relative).
        a = aitken["metrics"]["solid_floor_centre_uy_peak"]
        b = iqn["metrics"]["solid_floor_centre_uy_peak"]
        self.assertLess(a, 0.0)
        self.assertLess(abs(a - b), 1e-5 * abs(a))


class ReferenceHelpers(unittest.TestCase):
    def test_compare_flags_values_outside_tolerance(self):
        stored = {"a": {"value": 1.0, "rel": 0.1}, "b": {"value": 0.0, "abs": 1e-3}, "c": {"value": True}}
        self.assertEqual(rc.compare(stored, {"a": 1.05, "b": 5e-4, "c": True}), [])
        failures = rc.compare(stored, {"a": 1.2, "b": 2e-3, "c": False})
        self.assertEqual(len(failures), 3)
        self.assertEqual(rc.compare({"d": {"value": 1.0}}, {}), ["d: missing from the run's metrics"])
        self.assertEqual(len(rc.compare({"e": {"value": 1.0, "rel": 0.1}}, {"e": math.nan})), 1)

    def test_coarse_scene_applies_the_changes(self):
        for path in rc.reference_files():
            reference = rc.load_reference(path)
            scene = rc.coarse_scene(reference)
            self.assertTrue(scene["name"].endswith("_coarse"))
            for dotted, value in reference.get("changes", {}).items():
                node = scene
                for key in dotted.split("."):
                    node = node[int(key)] if isinstance(node, list) else node[key]
                self.assertEqual(node, value, dotted)


if __name__ == "__main__":
    unittest.main()
