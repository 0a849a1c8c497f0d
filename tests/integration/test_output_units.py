"""unit.output_units: the one unit table (tools/pfsi_launcher/units.py) behind history_units.json and the plot axes.

Every column the shipped scenes can produce has a unit: the columns are built from the components' own header
code (the string literals of fluid_pfem/FluidRecorder.cpp historyColumns, solid_fem/SolidSimulation.cpp and
coupler/Coupler.cpp) and the names each cases/*.json gives its walls, probes, fronts and reaction sets. Also
the plot order of tools/plot_history.py (forces, impulse, mass, energy first) and the colour range of
tools/plot_particles.py.
"""
import json
import re
import sys
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

from pfsi_launcher import units  # noqa: E402
from pfsi_launcher.units import UNKNOWN, label, unit, units_of  # noqa: E402


def literals(path, start, end):
    """The string literals of the source between the first `start` and the next `end` after it."""
    text = (ROOT / path).read_text()
    body = text[text.index(start):]
    body = body[:body.index(end)]
    return re.findall(r'"([^"\\]*)"', body)


def fluid_columns(fluid):
    words = literals("fluid_pfem/FluidRecorder.cpp", "std::vector<std::string> historyColumns", "return c;")
    fixed = [w for w in words if not w.startswith("_") and w not in ("p_", "front_")]
    assert "_force_x" in words and "p_" in words and "front_" in words, words   # the families the code builds
    names = list(fixed)
    for wall in fluid.get("walls", []):
        names += [f"{wall['name']}_force_x", f"{wall['name']}_force_y"]
    names += [f"p_{p['name']}" for p in fluid.get("probes", [])]
    if fluid.get("front"):
        names.append(f"front_{fluid['front'].get('name', 'front')}")
    return names


def solid_columns(structure):
    words = literals("solid_fem/SolidSimulation.cpp", "std::vector<std::string> columns", "m_history.open")
    fixed = [w for w in words if not w.startswith("_")]
    assert "_ux" in words and "_fx" in words, words
    names = list(fixed)
    for p in structure.get("probes", []):
        names += [f"{p['name']}_ux", f"{p['name']}_uy"]
    for r in structure.get("reactions", []):
        names += [f"{r['name']}_fx", f"{r['name']}_fy"]
    return names


def coupling_columns():
    return literals("coupler/Coupler.cpp", '"/history_coupling.csv"', "},")[1:]


def shipped_columns():
    """{case file: its columns} for every cases/*.json with a fluid or a structure section."""
    found = {}
    for path in sorted((ROOT / "cases").glob("*.json")):
        if path.name.endswith(".reference.json"):
            continue
        scene = json.loads(path.read_text())
        names = []
        fluid, structure = scene.get("fluid"), scene.get("structure")
        if isinstance(fluid, dict) and fluid.get("solver", "fluid_pfem") == "fluid_pfem":
            names += fluid_columns(fluid)
        if isinstance(structure, dict) and structure.get("solver", "solid_fem") == "solid_fem":
            names += solid_columns(structure)
        if isinstance(fluid, dict) and isinstance(structure, dict):
            names += coupling_columns()
        found[path.name] = names
    return found


class UnitTable(unittest.TestCase):
    def test_every_column_of_the_shipped_scenes_has_a_unit(self):
        cases = shipped_columns()
        self.assertGreater(len(cases), 20)
        self.assertIn("interface_work", coupling_columns())
        missing = {case: [n for n in names if unit(n) == UNKNOWN] for case, names in cases.items()}
        self.assertEqual({c: m for c, m in missing.items() if m}, {})
        seen = sorted({n for names in cases.values() for n in names})
        self.assertIn("obstacle_force_x", seen)
        self.assertIn("front_x", seen)

    def test_exact_names_families_and_prefixes(self):
        self.assertEqual(unit("time"), "s")
        self.assertEqual(unit("target_force"), "N/m")
        self.assertEqual(unit("plate_force_y"), "N/m")        # a wall named by the scene
        self.assertEqual(unit("p_stagnation"), "Pa")
        self.assertEqual(unit("front_x"), "m")
        self.assertEqual(unit("tip_uy"), "m")
        self.assertEqual(unit("base_fx"), "N/m")
        self.assertEqual(unit("picard_iterations"), "1")
        self.assertEqual(unit("fluid_kinetic_energy"), "J/m")  # history.csv prefixes a name two components write
        self.assertEqual(unit("solid_solves"), "1")
        self.assertEqual(unit("fluid_mass"), "kg/m")
        self.assertEqual(unit("momentum_x"), "N s/m")

    def test_metrics_take_their_columns_unit(self):
        self.assertEqual(unit("kinetic_energy_final"), "J/m")
        self.assertEqual(unit("solid_tip_uy_peak"), "m")
        self.assertEqual(unit("wall_impulse"), "N s/m")
        self.assertEqual(unit("obstacle_tip_ux_peak_time"), "s")
        self.assertEqual(unit("tip_ux_permanent"), "m")
        self.assertEqual(unit("picard_iterations_mean"), "1")

    def test_docs_list_every_declared_unit(self):
        text = (ROOT / "docs" / "launcher.md").read_text()
        section = text[text.index("## Units"):]
        missing = [n for n in list(units.COLUMNS) + list(units.METRICS) + list(units.FIELDS)
                   if f"`{n}`" not in section and n not in ("stress_xx", "stress_yy", "stress_xy", "stress_zz")]
        self.assertEqual(missing, [], "docs/launcher.md 'Units' does not list these")

    def test_unknown_is_a_question_mark(self):
        self.assertEqual(unit("frobnication"), "?")
        self.assertEqual(units_of(["time", "frobnication"]), {"time": "s", "frobnication": "?"})
        self.assertEqual(label("frobnication"), "frobnication [?]")
        self.assertEqual(label("omega"), "omega [-]")
        self.assertEqual(label("dt"), "dt [s]")
        self.assertEqual(units.field_unit("pressure"), "Pa")

    def test_history_plot_leads_with_forces_impulse_mass_energy(self):
        sys.path.insert(0, str(ROOT / "tools"))
        import plot_history
        names = ["dt", "picard_iterations", "particles", "fluid_area", "fluid_mass", "mass_drift", "kinetic_energy",
                 "momentum_x", "plate_force_x", "plate_force_y", "target_force", "p_centre", "area_change_remesh",
                 "fluid_energy_balance", "iterations", "tip_uy", plot_history.IMPULSE]
        order = plot_history.panel_order(names)
        self.assertEqual(order[:4], ["target_force", plot_history.IMPULSE, "plate_force_x", "plate_force_y"])
        self.assertEqual(set(order[4:7]), {"fluid_area", "fluid_mass", "mass_drift"})
        self.assertEqual(set(order[7:9]), {"kinetic_energy", "fluid_energy_balance"})
        self.assertEqual(order[-4:], ["dt", "picard_iterations", "particles", "area_change_remesh"])
        self.assertEqual(plot_history.running_impulse([0.0, 0.1, 0.3], [0.0, 10.0, 20.0]), [0.0, 1.0, 5.0])

    def test_particle_colours_span_the_1st_to_99th_percentile(self):
        import numpy as np
        import plot_particles
        values = np.concatenate([np.linspace(0.0, 100.0, 1001), [1e6]])   # one splash spike
        lo, hi = plot_particles.colour_range(values, "percentile")
        self.assertLess(hi, 101.0)
        self.assertGreaterEqual(lo, 0.0)
        self.assertEqual(plot_particles.colour_range(values, "full"), (0.0, 1e6))
        self.assertEqual(plot_particles.colour_range(np.full(5, 3.0), "percentile"), (3.0, 6.0))


if __name__ == "__main__":
    unittest.main()
