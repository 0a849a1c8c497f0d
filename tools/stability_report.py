#!/usr/bin/python3
"""pfsi stability suite (issue 6 item 3; cases/stability.md): run the deliberately hard scenes and check the pass
criteria on each run's summary.json and history.csv.

Usage: stability_report.py [--out DIR] [--bin-dir DIR] [--markdown FILE] [--no-run] [SCENE ...]
       stability_report.py --effects [--repeat N] [--out DIR] [--bin-dir DIR] [--markdown FILE]

Without SCENE every cases/stability_*.json is run (through tools/launcher.py, one after the other) into
DIR/<scene>/ (default out/stability/); --no-run reads runs already there. Prints, and with --markdown writes, a
table per scene: completed, dt cuts with their reasons, NaN / inverted elements, mass drift, energy max rise,
coupling convergence, and the verdict against the criteria below. Exit 0 when every scene passes, 1 otherwise.

Pass criteria (the issue's, never loosened; `check()` below):
- the run completes: exit 0 and t_end reached (dt cuts allowed, each reported with its reason);
- no NaN: every number in history.csv and in summary.json metrics is finite; no inverted element in an accepted
  state: the run did not stop on an inverted element (accepted steps are checked by the solvers, which reject
  a step with J <= 0; such rejections are dt cuts and are listed);
- mass drift < 2 %: max over accepted steps of |fluid_mass / fluid_mass(0) - 1|;
- energy: the total energy never rises above its initial value by more than 1 %: max_t (E - E0) / scale <= 0.01,
  with the runs' own energy budget (docs/fluid.md "Energy"): rigid targets `energy_max_rise` (E = the fluid's
  balance K + potential + viscous dissipation + work on walls, scale = K(0) + the range of the potential),
  coupled runs `coupled_energy_max_rise` (tools/coupled_report.py: fluid balance - interface work + structure
  kinetic + elastic + plastic). A run without them: E = fluid kinetic (+ potential) + structure kinetic +
  internal energy from history.csv, scale = E0;
- coupling converged at every accepted step (coupled runs): the coupler's `converged_all` is true.

--effects: the effect-off comparisons of docs/effects.md instead: the 100 m/s coarse bird with each effect on and
off (`effect_pair`), N runs each, wall impulse and the fluid's assembly / wall time (medians).

Python 3 standard library only (plus the launcher it starts).
"""

import argparse
import csv
import json
import math
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LAUNCHER = ROOT / "tools" / "launcher.py"
PYTHON = "/usr/bin/python3"

MASS_DRIFT_MAX = 0.02
ENERGY_RISE_MAX = 0.01


def stability_scenes():
    return sorted(ROOT.glob("cases/stability_*.json"))


def run_scene(scene_path, out_dir, bin_dir=None, timeout=600):
    """Runs one scene through the launcher; returns (exit code, wall seconds)."""
    command = [PYTHON, str(LAUNCHER), str(scene_path), "--out", str(out_dir), "--no-plots",
               "--progress-interval", "60"]
    if bin_dir:
        command += ["--bin-dir", str(bin_dir)]
    start = time.monotonic()
    result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
    (Path(out_dir) / "launcher_stderr.txt").write_text(result.stderr)
    return result.returncode, time.monotonic() - start


def read_history(path):
    """(header, rows as lists of floats or None for empty cells); non-numbers (nan, inf) are kept as floats."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(f) if r]
    header = rows[0]
    body = []
    for r in rows[1:]:
        if len(r) != len(header):
            continue
        body.append([float(v) if v != "" else None for v in r])
    return header, body


def column(header, rows, name):
    if name not in header:
        return None
    i = header.index(name)
    return [r[i] for r in rows]


def first_column(header, rows, names):
    for name in names:
        values = column(header, rows, name)
        if values is not None:
            return name, values
    return None, None


def non_finite(value):
    """Paths of the non-finite numbers inside a JSON value."""
    found = []

    def walk(node, path):
        if isinstance(node, float) and not math.isfinite(node):
            found.append(path)
        elif isinstance(node, dict):
            for k, v in node.items():
                walk(v, f"{path}.{k}" if path else k)
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{path}[{i}]")

    walk(value, "")
    return found


def has_gravity(scene):
    gravity = (scene.get("fluid") or {}).get("gravity") or [0, 0]
    effects = scene.get("effects") or {}
    return any(g != 0 for g in gravity) and effects.get("gravity", True)


def energy_series(header, rows, scene):
    """(E(t) list, description) of the total mechanical energy from history.csv columns, or (None, why)."""
    parts = []
    fluid_kinetic = first_column(header, rows, ["fluid_energy_kinetic", "kinetic_energy", "fluid_kinetic_energy"])
    if fluid_kinetic[0]:
        parts.append(fluid_kinetic)
        potential = first_column(header, rows, ["fluid_energy_potential"])
        if potential[0]:
            parts.append(potential)
        elif has_gravity(scene):
            return None, "gravity on but no fluid_energy_potential column: E(t) unknown"
    for names in (["solid_kinetic_energy"], ["internal_energy", "solid_internal_energy"]):
        found = first_column(header, rows, names)
        if found[0]:
            parts.append(found)
    if not parts:
        return None, "no energy column in history.csv"
    series = []
    for i in range(len(rows)):
        values = [p[1][i] for p in parts]
        series.append(None if any(v is None for v in values) else sum(values))
    return series, " + ".join(p[0] for p in parts)


def analyse(out_dir, scene):
    """Every figure of the pass criteria for the run in out_dir (scene = the parsed scene JSON)."""
    out_dir = Path(out_dir)
    summary = json.loads((out_dir / "summary.json").read_text())
    metrics = summary.get("metrics", {})
    t_end = float(scene["time"]["end"])
    r = {"scene": scene["name"], "exit_code": summary.get("exit_code"), "status": summary.get("status"),
         "message": summary.get("message", ""), "processes": summary.get("processes", []),
         "wall_time_s": summary.get("wall_time_s"), "steps": summary.get("steps"),
         "simulated_time_s": summary.get("simulated_time_s", 0.0), "dt_cuts": summary.get("dt_cuts", [])}
    r["completed"] = r["exit_code"] == 0 and r["simulated_time_s"] >= t_end * (1 - 1e-6)
    header, rows = read_history(out_dir / "history.csv") if (out_dir / "history.csv").is_file() else ([], [])
    bad_cells = [(header[j], rows[i][0]) for i in range(len(rows)) for j, v in enumerate(rows[i])
                 if v is not None and not math.isfinite(v)]
    r["non_finite"] = [f"history.csv {name} at t = {t}" for name, t in bad_cells[:5]] + \
        [f"summary.json metrics.{p}" for p in non_finite(metrics)[:5]]
    r["stopped_on_inverted"] = (r["exit_code"] != 0 and "inverted" in (r["message"] or "")) or any(
        (summary.get("components", {}).get(c, {}) or {}).get("status") == "inverted_element"
        for c in summary.get("components", {}))
    r["inverted_cuts"] = sum(1 for c in r["dt_cuts"] if c.get("reason") == "inverted_element")
    # mass drift: max over the accepted steps
    mass = column(header, rows, "fluid_mass")
    if mass and mass[0] is not None:
        m0 = metrics.get("fluid_mass_initial", mass[0])
        drifts = [abs(m / m0 - 1) for m in mass if m is not None and math.isfinite(m)]
        r["mass_drift_max"] = max(drifts) if drifts else None
        r["mass_drift_final"] = mass[-1] / m0 - 1 if mass[-1] is not None else None
    else:
        r["mass_drift_max"] = metrics.get("area_drift_max")
        r["mass_drift_final"] = metrics.get("mass_drift")
    # energy
    coupled = "coupler" in r["processes"]
    key = "coupled_energy_max_rise" if coupled else "energy_max_rise"
    if isinstance(metrics.get(key), (int, float)):
        r["energy_max_rise"] = metrics[key]
        r["energy_source"] = f"summary {key}"
    else:
        series, what = energy_series(header, rows, scene)
        initial = metrics.get("kinetic_energy_initial") if what.startswith("kinetic_energy") and \
            " + " not in what else None
        if series is None:
            r["energy_max_rise"], r["energy_source"] = None, what
        else:
            values = [e for e in series if e is not None]
            e0 = initial if initial else (values[0] if values else None)
            r["energy_max_rise"] = (max(values) - e0) / abs(e0) if values and e0 else None
            r["energy_source"] = f"history {what}" + (" (E0 from kinetic_energy_initial)" if initial else "")
    # coupling
    coupling = summary.get("coupling")
    r["coupled"] = "coupler" in r["processes"]
    r["coupling_converged_all"] = coupling.get("converged_all") if isinstance(coupling, dict) else None
    r["coupling_iterations_max"] = coupling.get("iterations_max") if isinstance(coupling, dict) else None
    r["failures"] = check(r)
    return r


def check(r):
    """The issue's pass criteria; a list of what fails (empty = pass)."""
    failures = []
    if not r["completed"]:
        failures.append(f"not completed: exit {r['exit_code']}, t = {r['simulated_time_s']}: {r['message']}")
    if r["non_finite"]:
        failures.append("non-finite values: " + "; ".join(r["non_finite"]))
    if r["stopped_on_inverted"]:
        failures.append("stopped on an inverted element")
    if r["mass_drift_max"] is None or not r["mass_drift_max"] < MASS_DRIFT_MAX:
        failures.append(f"mass drift max {fmt_pct(r['mass_drift_max'])} (criterion < 2 %)")
    if r["energy_max_rise"] is None or not r["energy_max_rise"] <= ENERGY_RISE_MAX:
        failures.append(f"energy max rise {fmt_pct(r['energy_max_rise'])} (criterion <= 1 %; {r['energy_source']})")
    if r["coupled"] and r["coupling_converged_all"] is not True:
        failures.append(f"coupling not converged at every accepted step (converged_all = "
                        f"{r['coupling_converged_all']})")
    return failures


def fmt_pct(value):
    return "n/a" if value is None else f"{100 * value:+.2f} %"


def cut_summary(cuts):
    """'3 (fluid_pfem picard_not_converged x2, fluid_pfem cfl x1 over 40 steps)'."""
    if not cuts:
        return "0"
    counts = {}
    for c in cuts:
        key = f"{c.get('process')} {c.get('reason')}"
        n, steps = counts.get(key, (0, 0))
        counts[key] = (n + 1, steps + (c.get("steps") or 1))
    parts = [f"{k} x{n}" + (f" ({s} steps)" if s != n else "") for k, (n, s) in counts.items()]
    return f"{len(cuts)}: " + ", ".join(parts)


def markdown(results, command):
    lines = ["| scene | completed | dt cuts (process reason x count) | NaN / inverted | mass drift max | "
             "energy max rise | coupling converged | wall s | verdict |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        nan = "NaN" if r["non_finite"] else "none"
        inverted = "stopped" if r["stopped_on_inverted"] else (
            f"none accepted ({r['inverted_cuts']} rejected)" if r["inverted_cuts"] else "none")
        coupling = "—" if not r["coupled"] else (
            f"{'yes' if r['coupling_converged_all'] else 'NO'} (max {r['coupling_iterations_max']} it.)")
        verdict = "pass" if not r["failures"] else "FAIL: " + "; ".join(r["failures"])
        wall = f"{r['wall_time_s']:.0f}" if isinstance(r["wall_time_s"], (int, float)) else "?"
        lines.append(f"| `{r['scene']}` | {'yes' if r['completed'] else 'NO'} ({r['steps']} steps) | "
                     f"{cut_summary(r['dt_cuts'])} | {nan} / {inverted} | {fmt_pct(r['mass_drift_max'])} | "
                     f"{fmt_pct(r['energy_max_rise'])} | {coupling} | {wall} | {verdict} |")
    lines.append("")
    lines.append("Every dt cut:")
    lines.append("")
    any_cut = False
    for r in results:
        for c in r["dt_cuts"]:
            any_cut = True
            steps = f" ({c['steps']} steps)" if (c.get("steps") or 1) > 1 else ""
            detail = f" — {c['detail']}" if c.get("detail") and c.get("detail") != c.get("reason") else ""
            lines.append(f"- `{r['scene']}` t = {c['time']:.6g} s: dt {c['dt_before']:.3g} → {c['dt_after']:.3g} s, "
                         f"{c['process']}: **{c['reason']}**{steps}{detail}")
    if not any_cut:
        lines.append("- none")
    lines.append("")
    lines.append(f"Command: `{command}`")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------------------------------------
# Effects (issue 6 item 4, docs/effects.md): the same scene with one effect on and off
# ----------------------------------------------------------------------------------------------------------

EFFECTS_BASE = ROOT / "cases" / "bird_rigid_plate_coarse.json"
PLASTICITY_BASE = ROOT / "cases" / "solid_plastic_punch.json"
EFFECT_COMPARISONS = ["gravity", "viscosity", "plasticity"]
# Per comparison: the result metric compared and the cost figures (component summary, key path).
EFFECT_RESULT = {"gravity": "wall_impulse", "viscosity": "wall_impulse", "plasticity": "solid_punch_fy_final"}


def effect_pair(effect):
    """(scene with the effect on, the same scene with it off). gravity, viscosity: the 100 m/s coarse bird on a
    rigid plate (gravity, absent there, added as (0, -9.81) m/s^2) and the same with "effects": {effect: false}.
    plasticity: the J2 punch (cases/solid_plastic_punch.json) and the same block neo-Hookean (an elastic material
    is how a scene switches plasticity off: the override is refused for a plastic material, docs/scene.md)."""
    if effect == "plasticity":
        on = json.loads(PLASTICITY_BASE.read_text())
        off = json.loads(json.dumps(on))
        material = on["structure"]["material"]
        off["structure"]["material"] = {"type": "neo_hookean", "E": material["E"], "nu": material["nu"],
                                        "density": material["density"]}
    else:
        on = json.loads(EFFECTS_BASE.read_text())
        if effect == "gravity":
            on["fluid"]["gravity"] = [0.0, -9.81]
        off = json.loads(json.dumps(on))
        off["effects"] = {effect: False}
    on["name"] = f"effects_{effect}_on"
    off["name"] = f"effects_{effect}_off"
    return on, off


def run_content(content, out_dir, bin_dir=None, timeout=600):
    """Writes content to out_dir/scene.json and runs it into out_dir/run; returns (exit code, summary, the
    standalone component's own summary or None)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    scene_path = out_dir / "scene.json"
    scene_path.write_text(json.dumps(content, indent=1))
    code, _ = run_scene(scene_path, out_dir / "run", bin_dir, timeout)
    summary = json.loads((out_dir / "run" / "summary.json").read_text())
    component = None
    for name in ("fluid", "solid"):
        path = out_dir / "run" / f"summary_{name}.json"
        if path.is_file():
            component = json.loads(path.read_text())
    return code, summary, component


def effects_markdown(out_root, bin_dir, repeats):
    """Runs every comparison `repeats` times (on, off alternately) and tabulates result and cost."""
    lines = ["| effect off | effects listed (on → off) | processes | result on → off | change | "
             "work counters on → off | steps on → off | cost on → off: s, median (min–max) |",
             "|---|---|---|---|---|---|---|---|"]
    for effect in EFFECT_COMPARISONS:
        runs = {"on": [], "off": []}
        for k in range(repeats):
            for label, content in zip(("on", "off"), effect_pair(effect)):
                code, summary, component = run_content(content, Path(out_root) / f"{effect}_{label}_{k}", bin_dir)
                if code != 0:
                    raise SystemExit(f"{content['name']}: exit {code}: {summary.get('message')}")
                runs[label].append((summary, component))
        on, off = runs["on"][0][0], runs["off"][0][0]
        key = EFFECT_RESULT[effect]
        r_on, r_off = on["metrics"][key], off["metrics"][key]

        def spread(label, getter):
            values = sorted(getter(s, c) for s, c in runs[label])
            return f"{values[len(values) // 2]:.2f} ({values[0]:.2f}–{values[-1]:.2f})"

        if effect == "plasticity":
            counters = (f"return map calls {on['metrics']['solid_return_map_calls']} → "
                        f"{off['metrics']['solid_return_map_calls']}; Newton iterations per step "
                        f"{on['metrics']['solid_newton_iterations_mean']:.1f} → "
                        f"{off['metrics']['solid_newton_iterations_mean']:.1f}")
            cost = (f"solid_fem wall {spread('on', lambda s, c: c['wall_time_s'])} → "
                    f"{spread('off', lambda s, c: c['wall_time_s'])}")
        else:
            counter = {"gravity": "fluid_gravity_element_evaluations", "viscosity": "fluid_viscous_element_evaluations"}[effect]
            counters = (f"{effect} element systems {on['metrics'].get(counter)} → {off['metrics'].get(counter)}; "
                        f"mass drift {fmt_pct(on['metrics']['mass_drift'])} → {fmt_pct(off['metrics']['mass_drift'])}")
            cost = (f"assembly {spread('on', lambda s, c: c['timings']['assembly_s'])} → "
                    f"{spread('off', lambda s, c: c['timings']['assembly_s'])}; fluid_pfem wall "
                    f"{spread('on', lambda s, c: c['wall_time_s'])} → {spread('off', lambda s, c: c['wall_time_s'])}")
        lines.append(f"| {effect} | {', '.join(on['effects']) or 'none'} → {', '.join(off['effects']) or 'none'} | "
                     f"{', '.join(on['processes'])} | `{key}` {r_on:.7g} → {r_off:.7g} | "
                     f"{100 * (r_off - r_on) / abs(r_on):+.4f} % | {counters} | {on['steps']} → {off['steps']} | "
                     f"{cost} |")
    lines.append("")
    lines.append(f"Costs: median (min–max) of {repeats} runs per variant, alternating on and off; seconds from the "
                 "standalone solver's summary (`timings.assembly_s`, `wall_time_s`).")
    return "\n".join(lines) + "\n"


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scenes", nargs="*", help="scene files (default: every cases/stability_*.json)")
    parser.add_argument("--out", default=str(ROOT / "out" / "stability"), help="folder of the runs")
    parser.add_argument("--bin-dir", help="folder of the executables (launcher --bin-dir)")
    parser.add_argument("--markdown", help="write the markdown table to this file")
    parser.add_argument("--no-run", action="store_true", help="analyse runs already in --out")
    parser.add_argument("--effects", action="store_true",
                        help="instead: the effect-off comparisons of docs/effects.md (result and cost)")
    parser.add_argument("--repeat", type=int, default=3, help="--effects: runs per variant (median cost)")
    args = parser.parse_args(argv)
    if args.effects:
        text = effects_markdown(Path(args.out) / "effects", args.bin_dir, args.repeat)
        text += f"\nCommand: `tools/stability_report.py {' '.join(argv)}`\n"
        print(text)
        if args.markdown:
            Path(args.markdown).write_text(text)
        return 0
    scenes = [Path(s).resolve() for s in args.scenes] or stability_scenes()
    results = []
    for path in scenes:
        scene = json.loads(path.read_text())
        out_dir = Path(args.out) / scene["name"]
        if not args.no_run:
            out_dir.mkdir(parents=True, exist_ok=True)
            code, wall = run_scene(path, out_dir, args.bin_dir)
            sys.stderr.write(f"{scene['name']}: exit {code} in {wall:.1f} s\n")
        results.append(analyse(out_dir, scene))
    text = markdown(results, "tools/stability_report.py " + " ".join(argv))
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text)
    return 0 if all(not r["failures"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
