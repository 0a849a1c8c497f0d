"""rigid_piston swapped in for solid_fem in coupled runs through the launcher (real coupler over TCP loopback):
against the mock fluid's exact monolithic answer, and carrying a real fluid_pfem water column (closed form)."""

import csv
import json
import math
import os
import shutil
import subprocess
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(os.environ.get("PFSI_TEST_OUT", "/tmp/pfsi_swap_tests"))
PISTON = {"command": ["/usr/bin/python3", "tools/participants/rigid_piston.py"], "name": "rigid_piston"}


def run_case(scene, name):
    """Run the launcher on `scene` (dict) in OUT/name; returns (exit code, output folder)."""
    folder = OUT / name
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    path = folder / "scene.json"
    path.write_text(json.dumps(scene, indent=1))
    result = subprocess.run(["/usr/bin/python3", str(ROOT / "tools" / "launcher.py"), str(path), "--out",
                             str(folder), "--no-plots", "--progress-interval", "5"], capture_output=True, text=True,
                            timeout=170)
    if result.returncode != 0:
        print(result.stderr)
    return result.returncode, folder


def column(folder, file, name):
    with open(folder / file) as f:
        return [float(row[name]) for row in csv.DictReader(f)]


def backward_euler_history(mass, damping, stiffness, load, dts):
    """x_{n+1} of m a + c v + k x = F from rest, backward Euler with the steps dts (the monolithic reference)."""
    x, v, xs = 0.0, 0.0, []
    for dt in dts:
        x1 = (load + mass * (x + dt * v) / dt**2 + damping * x / dt) / (mass / dt**2 + damping / dt + stiffness)
        x, v = x1, (x1 - x) / dt
        xs.append(x)
    return xs


class SwappedPiston(unittest.TestCase):
    def test_with_the_mock_fluid_every_step_is_the_monolithic_backward_euler_step(self):
        n, m, c, k, f0, kf, ma = 6, 2.0, 5.0, 400.0, -100.0, 50.0, 1.5
        scene = {"name": "swap_mock", "time": {"end": 0.3, "dt": 0.01, "dt_min": 1e-5, "output_interval": 0.1},
                 "fluid": {"solver": "mock_fluid", "interface_nodes": n, "load": [0.0, f0], "stiffness": kf,
                           "added_mass": ma, "added_mass_spread": 0.5},
                 "structure": {"solver": PISTON, "mass": m, "damping": c, "stiffness": k,
                               "interface": [[i / (n - 1), 0.0] for i in range(n)]},
                 "coupling": {"algorithm": "iqn-ils", "tolerance": 1e-11, "absolute_tolerance": 1e-15,
                              "max_iterations": 100}}
        code, folder = run_case(scene, "swap_mock")
        self.assertEqual(code, 0)
        x = column(folder, "history_solid.csv", "piston_displacement")
        dts = column(folder, "history_solid.csv", "dt")
        # sum over nodes of f0 - kf x - ma_i a: (m + n ma) a + c v + (k + n kf) x = n f0 (sum of ma_i = n ma)
        exact = backward_euler_history(m + n * ma, c, k + n * kf, n * f0, dts)
        self.assertEqual(len(x), 30)
        for step, (got, want) in enumerate(zip(x, exact), 1):
            self.assertLess(abs(got - want), 1e-7 * abs(want), f"step {step}")
        summary = json.loads((folder / "summary.json").read_text())
        self.assertTrue(summary["coupling"]["converged_all"])
        self.assertEqual(summary["processes"][1], "rigid_piston")

    def test_water_column_on_the_spring_oscillates_with_the_fluid_mass_added(self):
        scene = json.loads((ROOT / "cases" / "swap_piston_column.json").read_text())
        code, folder = run_case(scene, "swap_piston_column")
        self.assertEqual(code, 0)
        s, fluid = scene["structure"], scene["fluid"]
        body = fluid["bodies"][0]
        fluid_mass = body["density"] * body["width"] * body["height"]
        g = -fluid["gravity"][1]
        omega = math.sqrt(s["stiffness"] / (s["mass"] + fluid_mass))
        static = -fluid_mass * g / s["stiffness"]
        t = column(folder, "history_solid.csv", "time")
        x = column(folder, "history_solid.csv", "piston_displacement")
        v = column(folder, "history_solid.csv", "piston_velocity")
        load = column(folder, "history_solid.csv", "piston_load")
        fluid_load = column(folder, "history.csv", "tank_force_y")
        summary = json.loads((folder / "summary.json").read_text())
        self.assertTrue(summary["coupling"]["converged_all"])
        # interface equilibrium: the structure receives the fluid's total force (nonmatching, conservative M^T)
        for got, sent in zip(load, fluid_load):
            self.assertLess(abs(got - sent), 1e-8 * abs(sent))
        # first lowest point: velocity crossing zero upwards, closed form t = pi/omega. Measured +0.13 % (the water's
        # whole mass moves with the tank, the wall particles' share included since their velocity history is kept:
        # it was -6.0 % = an effective mass of 44.4 instead of 50 kg/m before); the piston alone would give -55 %.
        i = next(j for j in range(1, len(v)) if v[j - 1] < 0 <= v[j])
        t_low = t[i - 1] - v[i - 1] * (t[i] - t[i - 1]) / (v[i] - v[i - 1])
        print(f"first lowest point at {t_low:.5f} s, closed form {math.pi / omega:.5f} s; "
              f"depth {min(x):.4e} m, closed form {2 * static:.4e} m")
        self.assertLess(abs(t_low / (math.pi / omega) - 1), 0.01)
        # the whole history against the rigid-fluid backward Euler recursion (the same integrator as the fluid's and
        # the piston's; it damps the swing): depth of the first swing measured within 0.02 %, every step within
        # 0.13 % of the swing's depth (it was 23 % before the wall-history fix)
        rigid = backward_euler_history(s["mass"] + fluid_mass, 0.0, s["stiffness"], -fluid_mass * g,
                                       column(folder, "history_solid.csv", "dt"))
        self.assertLess(abs(min(x) / min(rigid) - 1), 0.005)
        deviation = max(abs(a - b) for a, b in zip(x, rigid)) / max(abs(b) for b in rigid)
        print(f"largest deviation from the backward Euler recursion: {deviation:.4f} of its depth")
        self.assertLess(deviation, 0.01)
        # oscillation about the static deflection -rho g H W / k: mean over the run (two periods; measured -0.3 %)
        mean = sum(x) / len(x)
        print(f"mean displacement {mean:.4e} m, static deflection {static:.4e} m")
        self.assertLess(abs(mean / static - 1), 0.02)
        # energy of the coupled system (docs/fluid.md "Energy"): the fluid's balance (kinetic + potential + viscous
        # dissipation + work on its walls) minus the work it passes to the tank, plus the piston's kinetic and spring
        # energy; it starts at 0 and must follow the rigid recursion's energy 1/2 M v^2 + 1/2 k x^2 + m_f g x (backward
        # Euler's own dissipation included) and never rise: measured within 0.94 % of the swing's energy
        # m_f g 2 |x_static| (1.54 J/m), largest value -1.5e-3 J/m.
        balance = column(folder, "history.csv", "fluid_energy_balance")
        given = column(folder, "history.csv", "fluid_work_on_interface")
        piston = [a + b for a, b in zip(column(folder, "history.csv", "solid_kinetic_energy"),
                                        column(folder, "history.csv", "elastic_energy"))]
        coupled = [b - w + e for b, w, e in zip(balance, given, piston)]
        dts = column(folder, "history_solid.csv", "dt")
        rigid_v = [rigid[0] / dts[0]] + [(rigid[j] - rigid[j - 1]) / dts[j] for j in range(1, len(rigid))]
        mass = s["mass"] + fluid_mass
        rigid_energy = [0.5 * mass * u * u + 0.5 * s["stiffness"] * y * y + fluid_mass * g * y
                        for y, u in zip(rigid, rigid_v)]
        swing = fluid_mass * g * 2 * abs(static)
        energy_error = max(abs(a - b) for a, b in zip(coupled, rigid_energy)) / swing
        print(f"coupled energy: largest {max(coupled):.3e} J/m, largest deviation from the recursion "
              f"{energy_error:.4f} of {swing:.3f} J/m")
        self.assertLess(max(coupled), 0.01 * swing)
        self.assertLess(energy_error, 0.03)

if __name__ == "__main__":
    unittest.main()
