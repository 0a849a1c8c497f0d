#!/usr/bin/python3
"""pfsi launcher: run one scene (docs/launcher.md).

Usage: launcher.py [SCENE.json] [--out DIR] [--bin-dir DIR] [--no-plots] [--force] [--transport ipc|tcp]

Reads the scene (size, nesting depth, NaN/overflow checked first: pfsi_launcher/scene_text.py), validates its top
level and the effects, locks the output folder (pfsi_launcher/run_folder.py), asks every executable it will start
to check its own sections (`EXE --scene FILE --check`), then starts only the processes the scene needs
(docs/scene.md), shows progress, stops every process when one fails or on Ctrl-C/SIGTERM, and writes the output
folder: history.csv, summary.json, PNG plots, logs/<process>.log. A run is ok only when the driving process (the
coupler, or the single solver) exited 0, wrote its summary with status ok and reached time.end. Exit codes: 0 ok,
2 bad input, 3 numerical failure, 4 participant lost, 130/143 interrupted by SIGINT/SIGTERM, 1 a launcher error.

Python 3 standard library only.
"""

from __future__ import annotations

import argparse
import csv
import ctypes
import json
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import traceback
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from pfsi_launcher.run_folder import FolderBusy, OutputLock, iso_time, make_socket_dir, \
    remove_stale_socket_dirs, write_secret  # noqa: E402
from pfsi_launcher.scene_text import MAX_NESTING_DEPTH, MAX_SCENE_BYTES, SAFE_NAME_RULE, SceneTextError, \
    is_safe_name, load_json_text, parse_scene_text, read_scene_text  # noqa: E402
from pfsi_launcher.scene_schema import SchemaError, validate as validate_schema  # noqa: E402
from pfsi_launcher.units import units_of  # noqa: E402
from pfsi_launcher.restart import CHECKPOINT_FOLDER, RestartError, read_restart_info, \
    write_restart_info  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SCENE = ROOT / "cases" / "bird_rigid_plate_coarse.json"

EXIT_OK, EXIT_LAUNCHER_ERROR, EXIT_BAD_INPUT, EXIT_NUMERICAL, EXIT_LOST = 0, 1, 2, 3, 4
STATUS_OF_EXIT = {EXIT_OK: "ok", EXIT_LAUNCHER_ERROR: "launcher_error", EXIT_BAD_INPUT: "bad_input",
                  EXIT_NUMERICAL: "numerical_failure", EXIT_LOST: "participant_lost"}
EXIT_OF_STATUS = {status: code for code, status in STATUS_OF_EXIT.items()}

TOP_LEVEL_KEYS = ["name", "description", "time", "effects", "fluid", "structure", "coupling", "report"]
REPORT_KEYS = ["peaks", "permanent", "reference", "plot_column"]
TIME_KEYS_POSITIVE = ["dt_min", "dt_max", "output_interval"]
KNOWN_SOLVERS = {"fluid": ["fluid_pfem", "mock_fluid"], "structure": ["solid_fem", "mock_structure"]}
DEFAULT_SOLVER = {"fluid": "fluid_pfem", "structure": "solid_fem"}
COMPONENT_OF_ROLE = {"fluid": "fluid", "structure": "solid"}
EFFECTS = ["gravity", "viscosity", "surface_pressure", "compressibility", "deformable_structure", "plasticity"]
# What the scene must contain for an effect to be on (used in the message when an override asks for it).
EFFECT_SOURCE = {
    "gravity": "a non-zero fluid.gravity",
    "viscosity": "a body with viscosity > 0",
    "surface_pressure": "a non-zero fluid.surface_pressure",
    "compressibility": "a fluid body with an eos",
    "deformable_structure": "a structure section",
    "plasticity": "a plastic structure material (yield_stress > 0 or a plastic/J2 type)",
}

# Effects that no solver can switch off by itself: turning them off while the content has them is contradictory.
EFFECT_OFF_CONTRADICTION = {
    "deformable_structure": "the scene has a structure section, which would still be simulated: for a rigid target "
                            "remove the structure and coupling sections (the fluid then runs alone)",
    "plasticity": "the structure material is plastic and solid_fem has no elastic-only mode of it: use an elastic "
                  "material type (linear_elastic or neo_hookean), which never runs the return map",
}

CHECK_TIMEOUT_S = 60.0
GRACE_AFTER_FAILURE_S = 5.0    # others may stop by themselves (the coupler names the lost peer, shuts the rest)
GRACE_AFTER_SUCCESS_S = 10.0   # participants leave after SHUTDOWN
GRACE_WITHOUT_COUPLER_S = 2.0  # after a failure, once the coupler is gone, nothing is left to wait for
GRACE_AFTER_TERM_S = 3.0       # SIGTERM, then SIGKILL
ERROR_LINE = re.compile(r"\berror\b|\bfatal\b|\blost\b|traceback|terminate called|assertion|abort",
                        re.IGNORECASE)
EXIT_START_FAILED = 127        # the exit code recorded for a process whose exec failed (as a shell does)
END_TOLERANCE = 1e-9           # relative to time.end: the run reached time.end
LOST_REPORT = re.compile(r"participant '([^']+)' lost")   # protocol::ParticipantLost::what() (protocol/Client.hpp)


class BadInput(Exception):
    """A user error; the message starts with the field it names ("time.end: ...")."""


def bad(field, message):
    raise BadInput(f"{field}: {message}")


# ----------------------------------------------------------------------------------------------------------
# Scene reading and validation
# ----------------------------------------------------------------------------------------------------------

def load_scene(path: Path, is_default: bool) -> Any:
    """The parsed scene; BadInput naming the file when missing, unreadable, larger than MAX_SCENE_BYTES, nested
    deeper than MAX_NESTING_DEPTH or not JSON, or naming the field of a NaN/Infinity or overflowing number."""
    if not path.is_file():
        if is_default:
            bad("scene", f"the default scene {path} does not exist yet (it comes with the fluid solver); "
                         "pass a scene file: ./run_case SCENE.json")
        bad("scene", f"file not found: {path}")
    try:
        return parse_scene_text(read_scene_text(path, MAX_SCENE_BYTES), str(path))
    except SceneTextError as error:
        raise BadInput(str(error)) from None


def is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def require_positive(section, key, field, required):
    if key not in section:
        if required:
            bad(field, "is missing (required): expected a number > 0")
        return None
    value = section[key]
    if not is_number(value) or value <= 0:
        bad(field, f"expected a number > 0, got {json.dumps(value)}")
    return value


def validate_top_level(scene):
    """Checks what the launcher itself reads: keys, name, time, sections. Returns (name, time section)."""
    if not isinstance(scene, dict):
        bad("scene", f"the top level must be a JSON object, got {type(scene).__name__}")
    for key in scene:
        if key not in TOP_LEVEL_KEYS:
            field = key if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key) else json.dumps(key)   # "" or ":" named too
            bad(field, f"unknown top-level key; expected one of {', '.join(TOP_LEVEL_KEYS)}")
    if "name" not in scene:
        bad("name", "is missing (required): a string naming the output folder out/<name>/")
    name = scene["name"]
    if not is_safe_name(name):
        bad("name", f"expected {SAFE_NAME_RULE} (it names the output folder out/<name>/), "
                    f"got {json.dumps(name)}")
    if "description" in scene and not isinstance(scene["description"], str):
        bad("description", "expected a string")
    if "time" not in scene:
        bad("time", "is missing (required): an object with end and dt")
    timing = scene["time"]
    if not isinstance(timing, dict):
        bad("time", f"expected an object, got {json.dumps(timing)}")
    end = require_positive(timing, "end", "time.end", True)
    dt = require_positive(timing, "dt", "time.dt", True)
    extra = {key: require_positive(timing, key, f"time.{key}", False) for key in TIME_KEYS_POSITIVE}
    if dt > end:
        bad("time.dt", f"expected dt <= time.end = {end}, got {dt}")
    if extra["dt_min"] is not None and extra["dt_min"] > dt:
        bad("time.dt_min", f"expected dt_min <= time.dt = {dt}, got {extra['dt_min']}")
    if extra["dt_max"] is not None and extra["dt_max"] < dt:
        bad("time.dt_max", f"expected dt_max >= time.dt = {dt}, got {extra['dt_max']}")
    for role in ("fluid", "structure", "coupling"):
        if role in scene and not isinstance(scene[role], dict):
            bad(role, f"expected an object, got {json.dumps(scene[role])}")
    if "fluid" not in scene and "structure" not in scene:
        bad("fluid", "a scene needs a fluid section, a structure section, or both")
    if "fluid" in scene and "structure" in scene and "coupling" not in scene:
        bad("coupling", "is missing (required when both fluid and structure are present)")
    validate_report(scene)
    return name, timing


def validate_report(scene):
    """The optional `report` block: case metrics computed by tools/coupled_report.py after the run."""
    report = scene.get("report")
    if report is None:
        return
    if not isinstance(report, dict):
        bad("report", f"expected an object, got {json.dumps(report)}")
    for key in report:
        if key not in REPORT_KEYS:
            bad(f"report.{key}", f"unknown key; expected one of {', '.join(REPORT_KEYS)}")
    for key in ("peaks", "permanent"):
        columns = report.get(key, [])
        if not isinstance(columns, list) or not all(isinstance(c, str) and c for c in columns):
            bad(f"report.{key}", f"expected a list of history.csv column names, got {json.dumps(columns)}")
    for key in ("reference", "plot_column"):
        if key in report and not (isinstance(report[key], str) and report[key]):
            bad(f"report.{key}", f"expected a non-empty string, got {json.dumps(report[key])}")
    if "reference" in report and "plot_column" not in report:
        bad("report.plot_column", "is missing: the history column to plot against report.reference")


def nonzero(value):
    """True when a number, or any number inside a list/object, is non-zero."""
    if is_number(value):
        return value != 0
    if isinstance(value, list):
        return any(nonzero(v) for v in value)
    if isinstance(value, dict):
        return any(nonzero(v) for v in value.values())
    return False


def find_values(node, key):
    """Every value stored under `key` anywhere inside a JSON tree."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k == key:
                yield v
            yield from find_values(v, key)
    elif isinstance(node, list):
        for v in node:
            yield from find_values(v, key)


def has_plastic_material(structure):
    if any(is_number(v) and v > 0 for v in find_values(structure, "yield_stress")):
        return True
    kinds = list(find_values(structure, "type")) + list(find_values(structure, "model"))
    return any(isinstance(k, str) and ("plastic" in k.lower() or "j2" in k.lower()) for k in kinds)


def effects_from_content(scene):
    """Which effects the scene simulates before overrides (docs/scene.md "Effects")."""
    fluid, structure = scene.get("fluid"), scene.get("structure")
    bodies = [s for s in (fluid, structure) if s is not None]
    return {
        "gravity": fluid is not None and nonzero(fluid.get("gravity")),
        "viscosity": any(is_number(v) and v > 0 for s in bodies for v in find_values(s, "viscosity")),
        "surface_pressure": fluid is not None and nonzero(fluid.get("surface_pressure")),
        "compressibility": fluid is not None and any(isinstance(b, dict) and "eos" in b
                                                     for b in (fluid.get("bodies") or [])),
        "deformable_structure": structure is not None,
        "plasticity": structure is not None and has_plastic_material(structure),
    }


def compute_effects(scene):
    """The list of effects on: content, then the `effects` overrides; unknown or impossible -> BadInput."""
    content = effects_from_content(scene)
    overrides = scene.get("effects", {})
    if not isinstance(overrides, dict):
        bad("effects", f"expected an object of effect names to true/false, got {json.dumps(overrides)}")
    for effect, value in overrides.items():
        field = f"effects.{effect}"
        if effect not in EFFECTS:
            bad(field, f"unknown effect; expected one of {', '.join(EFFECTS)}")
        if not isinstance(value, bool):
            bad(field, f"expected true or false, got {json.dumps(value)}")
        if value and not content[effect]:
            bad(field, f"forced on, but the scene lacks {EFFECT_SOURCE[effect]}")
        if not value and content[effect] and effect in EFFECT_OFF_CONTRADICTION:
            bad(field, f"switched off, but {EFFECT_OFF_CONTRADICTION[effect]}")
    return [e for e in EFFECTS if overrides.get(e, content[e])]


# ----------------------------------------------------------------------------------------------------------
# Which processes to start
# ----------------------------------------------------------------------------------------------------------

def signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


class Process:
    """One executable the launcher starts: name (logs, messages), role, output component, base command; `builtin`
    for the repository's own executables (fluid_pfem, solid_fem, coupler, mock_*), which get --force."""

    def __init__(self, name: str, role: str, component: str, command: list[str], builtin: bool = False) -> None:
        self.name, self.role, self.component, self.command = name, role, component, command
        self.builtin = builtin
        self.popen = None
        self.endpoint = None
        self.interface_nodes = None
        self.estimate: dict[str, Any] | None = None   # the --check reply's "estimate" object
        self.exit_code = None
        self.signaled_by_us = False
        self.stop_reason: str | None = None   # why the launcher signalled it ("did not exit within 10 s after ...")
        self.start_error: str | None = None   # "could not be started: ..." (exec failed)
        self.log = None

    def describe_exit(self) -> str:
        """How it ended, for messages. A process the launcher stopped is described by why it was stopped (the
        launcher's own SIGTERM/SIGKILL is not the cause)."""
        code = self.exit_code
        if self.start_error:
            return self.start_error
        if self.signaled_by_us and self.stop_reason:
            if code is not None and code < 0:
                return f"{self.stop_reason}; killed by the launcher ({signal_name(-code)})"
            return f"{self.stop_reason}; exited with code {code} after the launcher's SIGTERM"
        if code is not None and code < 0:
            return f"killed by {signal_name(-code)}"
        return f"exited with code {code}"


def executable(bin_dir, name, field):
    path = bin_dir / name
    if not (path.is_file() and os.access(path, os.X_OK)):
        bad(field, f"the executable '{name}' is missing from {bin_dir}: build it with tools/build.sh "
                   f"(or point PFSI_BIN_DIR / --bin-dir at the folder holding it)")
    return [str(path)]


def custom_command(solver, field):
    """The command of a {"command": [...], "name": ...} solver; relative paths are relative to the repository."""
    for key in solver:
        if key not in ("command", "name"):
            bad(f"{field}.{key}", "unknown key; expected command and optionally name")
    command = solver.get("command")
    if not isinstance(command, list) or not command or not all(isinstance(a, str) and a for a in command):
        bad(f"{field}.command", f"expected a non-empty list of strings, got {json.dumps(command)}")
    program = command[0]
    if "/" in program:
        path = Path(program) if Path(program).is_absolute() else ROOT / program
        if not (path.is_file() and os.access(path, os.X_OK)):
            bad(f"{field}.command[0]", f"'{program}' is not an executable file")
    elif shutil.which(program) is None:
        bad(f"{field}.command[0]", f"'{program}' is not found on PATH")
    name = solver.get("name", Path(command[-1]).stem)
    if not is_safe_name(name):
        bad(f"{field}.name", f"expected {SAFE_NAME_RULE} (it names the log file), got {json.dumps(name)}")
    return name, command


def participant(scene, role, bin_dir):
    section = scene[role]
    field = f"{role}.solver"
    solver = section.get("solver", DEFAULT_SOLVER[role])
    if isinstance(solver, str):
        if solver not in KNOWN_SOLVERS[role]:
            other = [r for r in KNOWN_SOLVERS if solver in KNOWN_SOLVERS[r]]
            hint = f" ('{solver}' is a {other[0]} solver)" if other else ""
            bad(field, f"unknown {role} solver '{solver}'{hint}; expected one of "
                       f"{', '.join(KNOWN_SOLVERS[role])} or {{\"command\": [...]}}")
        return Process(solver, role, COMPONENT_OF_ROLE[role], executable(bin_dir, solver, field), builtin=True)
    if isinstance(solver, dict):
        name, command = custom_command(solver, field)
        return Process(name, role, COMPONENT_OF_ROLE[role], command)
    bad(field, f"expected a solver name or {{\"command\": [...]}}, got {json.dumps(solver)}")


def plan_processes(scene, bin_dir):
    """Only fluid -> the fluid solver; only structure -> the structural solver; both -> both + coupler."""
    processes = [participant(scene, role, bin_dir) for role in ("fluid", "structure") if role in scene]
    if len(processes) == 2:
        if processes[0].name == processes[1].name:
            processes[1].name += "_structure"
        processes.append(Process("coupler", "coupler", "coupling", executable(bin_dir, "coupler", "coupler"),
                                 builtin=True))
    return processes


class Interrupted(Exception):
    """SIGINT/SIGTERM reached the launcher outside the supervised run (scene checks, plots)."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"interrupted by {signal_name(signum)}")
        self.signum = signum


class Interrupt:
    """The signal handler's state: the signal the launcher got, and the runner to stop once one is running (a
    second signal during the run kills at once). The handler only records: the waiting loops act on it."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self.runner: Runner | None = None

    def handle(self, signum: int, _frame: object = None) -> None:
        runner = self.runner
        if runner is not None:
            if runner.interrupted is not None:   # a second Ctrl-C: kill at once
                runner.terminate(runner.running(), signal.SIGKILL, "killed at once on a second interrupt")
            runner.interrupted = signum
        self.signum = signum

    def install(self) -> None:
        signal.signal(signal.SIGINT, self.handle)
        signal.signal(signal.SIGTERM, self.handle)

    def raise_if_set(self) -> None:
        if self.signum is not None:
            raise Interrupted(self.signum)


class ChildTimeout(Exception):
    pass


def kill_group(popen: subprocess.Popen) -> None:
    """SIGKILL the child's process group (its session: the child and whatever it started), then reap it."""
    try:
        os.killpg(popen.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        popen.communicate(timeout=5.0)
    except (subprocess.TimeoutExpired, ValueError, OSError):
        popen.kill()
        popen.wait()


def run_child(command: list[str], timeout_s: float, interrupt: Interrupt | None) -> tuple[int, str, str]:
    """Run a short-lived helper (a --check, a plot) in its own process group with PR_SET_PDEATHSIG, its output
    captured: (return code, stdout, stderr). On a timeout (ChildTimeout) or SIGINT/SIGTERM to the launcher
    (Interrupted) the whole group is killed first, so nothing is left behind. OSError when it cannot start."""
    popen = subprocess.Popen(command, cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, errors="replace", start_new_session=True,
                             preexec_fn=child_setup)
    deadline = time.monotonic() + timeout_s
    try:
        while True:
            try:
                stdout, stderr = popen.communicate(timeout=0.1)
                return popen.returncode, stdout, stderr
            except subprocess.TimeoutExpired:
                pass
            if interrupt is not None and interrupt.signum is not None:
                raise Interrupted(interrupt.signum)
            if time.monotonic() > deadline:
                raise ChildTimeout()
    except BaseException:
        kill_group(popen)
        raise


def check_command(process: Process, scene_path: Path, force: bool) -> list[str]:
    command = process.command + ["--scene", str(scene_path), "--check"]
    return command + ["--force"] if force and process.builtin else command


def run_check(process: Process, scene_path: Path, force: bool = False,
              interrupt: Interrupt | None = None) -> dict[str, Any]:
    """`EXE --scene FILE --check` (+ --force for a built-in executable): the JSON line it prints; BadInput with
    its message if it refuses; Interrupted (the check's process group killed) on SIGINT/SIGTERM."""
    try:
        returncode, stdout, stderr = run_child(check_command(process, scene_path, force), CHECK_TIMEOUT_S,
                                               interrupt)
    except ChildTimeout:
        bad(process.role, f"'{process.name} --check' did not answer within {CHECK_TIMEOUT_S:.0f} s")
    except OSError as error:
        bad(process.role, f"cannot run '{process.name}': {error}")
    lines = [line for line in stdout.splitlines() if line.strip()]
    reply = load_json_text(lines[-1]) if lines else None
    if returncode != 0 or not isinstance(reply, dict) or reply.get("ok") is not True:
        message = stderr.strip() or stdout.strip() or "no message"
        code = "killed by a signal" if returncode < 0 else f"exit {returncode}"
        raise BadInput(f"{process.name} --check refused the scene ({code}):\n{message}")
    nodes = reply.get("interface_nodes")
    process.interface_nodes = nodes if isinstance(nodes, int) and not isinstance(nodes, bool) else None
    estimate = reply.get("estimate")
    process.estimate = estimate if isinstance(estimate, dict) else None
    return reply


def memory_available(meminfo: Path = Path("/proc/meminfo")) -> int | None:
    """MemAvailable of /proc/meminfo in bytes; None when it cannot be read."""
    try:
        for line in meminfo.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                parts = line.split()
                return int(parts[1]) * (1024 if len(parts) < 3 or parts[2] == "kB" else 1)
    except (OSError, ValueError, IndexError):
        pass
    return None


def byte_size(count: float) -> str:
    for unit, size in (("GiB", 2 ** 30), ("MiB", 2 ** 20), ("KiB", 2 ** 10)):
        if count >= size:
            return f"{count / size:.3g} {unit}"
    return f"{count:.0f} B"


def estimated_memory(process: Process) -> float | None:
    value = (process.estimate or {}).get("memory_bytes")
    return float(value) if is_number(value) and value >= 0 else None


def describe_estimates(processes: list[Process]) -> str | None:
    """'fluid_pfem 1.2 GiB, 4000 steps; solid_fem 20 MiB' from the --check estimates (None without any)."""
    parts = []
    for process in processes:
        if process.estimate is None:
            continue
        items = []
        memory = estimated_memory(process)
        if memory is not None:
            items.append(byte_size(memory))
        for key, value in process.estimate.items():
            if key != "memory_bytes" and is_number(value):
                items.append(f"{value:g} {key.replace('_', ' ')}")
        parts.append(f"{process.name} " + (", ".join(items) or "no counts"))
    return "; ".join(parts) or None


def check_memory(processes: list[Process], force: bool, available: int | None) -> None:
    """BadInput when the processes' estimated memory (sum of the --check estimates' memory_bytes; a process
    without one counts 0) exceeds `available` (MemAvailable), unless --force."""
    known = [(p, estimated_memory(p)) for p in processes]
    known = [(p, m) for p, m in known if m is not None]
    total = sum(m for _, m in known)
    if force or available is None or not known or total <= available:
        return
    each = ", ".join(f"{p.name} {byte_size(m)}" for p, m in known)
    bad("estimate", f"the run needs about {byte_size(total)} of memory by the solvers' estimates ({each}), more "
                    f"than the {byte_size(available)} this machine has available (MemAvailable in /proc/meminfo): "
                    "use a coarser scene or free memory, or pass --force to run anyway")


def compare_interfaces(scene, processes):
    """Matching meshes need equal interface node counts on both sides (when both checks report one)."""
    fluid = next((p for p in processes if p.role == "fluid"), None)
    structure = next((p for p in processes if p.role == "structure"), None)
    if fluid is None or structure is None:
        return
    mapping = scene.get("coupling", {}).get("mapping", "matching")
    if isinstance(mapping, dict):
        mapping = mapping.get("type", "matching")
    if mapping != "matching":
        return
    if fluid.interface_nodes is not None and structure.interface_nodes is not None \
            and fluid.interface_nodes != structure.interface_nodes:
        bad("interface_nodes", f"the fluid ({fluid.name}) has {fluid.interface_nodes} interface nodes, the "
                               f"structure ({structure.name}) {structure.interface_nodes}: a matching mapping "
                               "(coupling.mapping) needs equal counts; use \"nonmatching\" or fix the meshes")


# ----------------------------------------------------------------------------------------------------------
# Running
# ----------------------------------------------------------------------------------------------------------

def free_port(address="127.0.0.1"):
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((address, 0))
        return s.getsockname()[1]


def bind_address(text: str) -> str:
    """--bind-address: an IPv4 address of this host (binding it is tried; nothing is sent)."""
    if not re.fullmatch(r"(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])(\.(25[0-5]|2[0-4][0-9]|1[0-9][0-9]|[1-9]?[0-9])){3}",
                        text):
        raise argparse.ArgumentTypeError(f"got {text!r}, expected an IPv4 address of this host such as 10.1.2.3")
    try:
        free_port(text)
    except OSError as error:
        raise argparse.ArgumentTypeError(f"cannot bind {text}: {error.strerror} (not an address of this host?)")
    return text


def child_setup():
    """In the child before exec: die with the launcher even if it is killed by SIGKILL (PR_SET_PDEATHSIG)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        pass


def duration(seconds):
    """'42 s', '3 min 20 s', '2 h 05 min'."""
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


class Progress:
    """PROGRESS lines -> one refreshing line on a tty, periodic lines otherwise."""

    def __init__(self, t_end, interval):
        self.t_end = t_end
        self.fields = None
        self.start = time.monotonic()
        self.tty = sys.stderr.isatty()
        self.interval = 0.2 if self.tty else interval
        self.last_shown = self.start
        self.lock = threading.Lock()
        self.line_open = False

    def update(self, fields):
        with self.lock:
            self.fields = fields

    def text(self):
        f = self.fields
        t = float(f.get("t", 0.0))
        t_end = float(f.get("t_end", self.t_end) or self.t_end)
        elapsed = time.monotonic() - self.start
        eta = elapsed * (t_end - t) / t if t > 0 else float("nan")
        parts = [f"t = {t:.4g} / {t_end:.4g} s ({100.0 * t / t_end:5.1f} %)"]
        for key, label in (("step", "step"), ("iterations", "iterations"), ("dt", "dt")):
            if key in f:
                parts.append(f"{label} {f[key]:.3g}" if key == "dt" else f"{label} {f[key]}")
        parts.append(f"wall {duration(elapsed)}")
        parts.append(f"ETA {duration(eta)}" if math.isfinite(eta) else "ETA ?")
        return "pfsi: " + "  ".join(parts)

    def tick(self, force=False):
        now = time.monotonic()
        with self.lock:
            if self.fields is None or (not force and now - self.last_shown < self.interval):
                return
            self.last_shown = now
            if self.tty:
                sys.stderr.write("\r\033[K" + self.text())
                self.line_open = True
            else:
                sys.stderr.write(self.text() + "\n")
            sys.stderr.flush()

    def message(self, text):
        """Print a line without breaking the refreshing progress line."""
        with self.lock:
            if self.line_open:
                sys.stderr.write("\r\033[K")
                self.line_open = False
            sys.stderr.write(text + "\n")
            sys.stderr.flush()

    def close(self):
        with self.lock:
            if self.line_open:
                sys.stderr.write("\n")
                self.line_open = False


def pump(process, stream, is_stdout, progress, progress_source, lost_reports):
    """Copy a child's stream to its log; parse PROGRESS from stdout; echo error lines from stderr and collect
    the names of participants it reports lost."""
    for line in iter(stream.readline, ""):
        text = line.rstrip("\n")
        if is_stdout and text.startswith("PROGRESS "):
            if progress_source:
                try:
                    progress.update(json.loads(text[len("PROGRESS "):]))
                except json.JSONDecodeError:
                    pass
            continue
        process.log.write(text + "\n")
        process.log.flush()
        if not is_stdout and ERROR_LINE.search(text):
            progress.message(f"[{process.name}] {text}")
            lost = LOST_REPORT.search(text)
            if lost:
                lost_reports.append(lost.group(1))
    stream.close()


def signal_group(process, sig):
    if process.popen is None:   # interrupted before it was started
        return
    try:
        os.killpg(process.popen.pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


class Runner:
    """Starts the processes, watches them, stops them all on failure or interruption."""

    def __init__(self, processes: list[Process], progress: Any, transport: str = "ipc",
                 bind_address: str | None = None) -> None:
        self.processes = processes
        self.progress = progress
        self.transport = transport
        self.bind_address = bind_address or "127.0.0.1"   # tcp: the interface the participants bind
        self.socket_dir: Path | None = None   # coupled runs: sockets (ipc) and the secret; removed by cleanup()
        self.secret_file: Path | None = None
        self.interrupted = None
        self.first_failure = None
        self.lost_reports = []   # names of participants the others reported lost, in order
        self.threads = []
        self.checkpoint_every = 0   # --checkpoint-every N, forwarded to the driver
        self.restart = False        # --restart: the driver continues from out_dir/checkpoints

    def coupled(self) -> bool:
        return any(p.role == "coupler" for p in self.processes)

    def driver(self) -> Process:
        """The process whose end decides the run: the coupler in a coupled run, else the single solver."""
        return next((p for p in self.processes if p.role == "coupler"), self.processes[0])

    def command_of(self, process: Process, scene_path: Path, out_dir: Path, force: bool) -> list[str]:
        command = process.command + ["--scene", str(scene_path), "--out", str(out_dir)]
        if process is self.driver() and process.builtin:   # restart (docs/restart.md): the driver drives it
            if self.checkpoint_every:
                command += ["--checkpoint-every", str(self.checkpoint_every),
                            "--checkpoint-dir", str(out_dir / CHECKPOINT_FOLDER)]
            if self.restart:
                command += ["--restart", str(out_dir / CHECKPOINT_FOLDER)]
        if process.endpoint:
            command += ["--serve", process.endpoint]
        if process.role == "coupler":
            fluid = next(p for p in self.processes if p.role == "fluid")
            structure = next(p for p in self.processes if p.role == "structure")
            command += ["--fluid", fluid.endpoint, "--structure", structure.endpoint]
        if self.secret_file is not None:   # the path only: the secret is never on a command line or in the env
            command += ["--secret-file", str(self.secret_file)]
        if force and process.builtin:
            command += ["--force"]
        return command

    def start(self, scene_path: Path, out_dir: Path, force: bool = False) -> None:
        if self.coupled():   # both transports: the folder holds the secret (and the ipc sockets)
            self.socket_dir = make_socket_dir()
            self.secret_file = write_secret(self.socket_dir)
        for process in self.processes:
            if self.coupled() and process.role != "coupler":
                process.endpoint = (f"ipc://{self.socket_dir}/{process.role}.sock" if self.transport == "ipc"
                                    else f"tcp://{self.bind_address}:{free_port(self.bind_address)}")
        self.write_endpoints(out_dir)
        for process in self.processes:   # participants first: they bind, the coupler connects
            if self.interrupted is not None:
                break
            command = self.command_of(process, scene_path, out_dir, force)
            process.log = open(out_dir / "logs" / f"{process.name}.log", "a" if self.restart else "w",
                               encoding="utf-8")
            if self.restart:
                process.log.write(f"--- restart from {out_dir / CHECKPOINT_FOLDER} ---\n")
            process.log.write("$ " + " ".join(command) + "\n")
            process.log.flush()
            try:
                process.popen = subprocess.Popen(command, cwd=ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                                 stderr=subprocess.PIPE, text=True, errors="replace", bufsize=1,
                                                 start_new_session=True, preexec_fn=child_setup)
            except OSError as error:   # e.g. the executable is being rebuilt: a named failure, nothing else starts
                process.start_error = f"could not be started: {error.strerror or error}"
                process.exit_code = EXIT_START_FAILED
                process.log.write(f"pfsi: {process.start_error}\n")
                self.first_failure = process
                self.progress.message(f"pfsi: {process.name} {process.start_error}; stopping the others")
                break
        progress_name = self.driver().name
        for process in self.processes:
            if process.popen is None:
                continue
            for stream, is_stdout in ((process.popen.stdout, True), (process.popen.stderr, False)):
                thread = threading.Thread(target=pump, daemon=True,
                                          args=(process, stream, is_stdout, self.progress,
                                                process.name == progress_name, self.lost_reports))
                thread.start()
                self.threads.append(thread)

    def write_endpoints(self, out_dir: Path) -> None:
        """out_dir/endpoints.json: where each participant binds and where the secret is (coupled runs; removed
        for a standalone run so that none is stale). For processes started outside the launcher (docs/studies.md
        "Across nodes")."""
        path = out_dir / "endpoints.json"
        if not self.coupled():
            path.unlink(missing_ok=True)
            return
        endpoints = {"transport": self.transport, "bind_address": self.bind_address if self.transport == "tcp" else None,
                     "secret_file": str(self.secret_file)}
        endpoints.update({p.role: p.endpoint for p in self.processes if p.role != "coupler"})
        write_json(path, endpoints)

    def running(self) -> list[Process]:
        return [p for p in self.processes if p.exit_code is None and p.popen is not None]

    def cleanup(self) -> None:
        """Remove the socket folder: the ipc socket files (libzmq leaves them behind) and the secret."""
        if self.socket_dir:
            shutil.rmtree(self.socket_dir, ignore_errors=True)

    def poll(self) -> None:
        """Record the processes that ended; report each unexpected end by name. Of the ends seen in one poll, a
        process killed by a signal counts as the first failure (the others are likely its consequence)."""
        ended = [p for p in self.running() if p.popen.poll() is not None]
        for process in ended:
            process.exit_code = process.popen.returncode
        for process in sorted(ended, key=lambda p: p.exit_code >= 0):
            if process.exit_code == 0 or process.signaled_by_us:
                continue
            if self.first_failure is None:
                self.first_failure = process
                self.progress.message(f"pfsi: {process.name} {process.describe_exit()}; stopping the others")
            else:
                self.progress.message(f"pfsi: {process.name} {process.describe_exit()}")

    def terminate(self, processes: list[Process], sig: int = signal.SIGTERM, reason: str | None = None) -> None:
        for process in processes:
            process.signaled_by_us = True
            if process.stop_reason is None:
                process.stop_reason = reason
            signal_group(process, sig)
            if sig != signal.SIGKILL:
                signal_group(process, signal.SIGCONT)   # a stopped process only sees SIGTERM once continued

    def waiting_reason(self, grace: float) -> str:
        """Why the survivors are stopped once `grace` has passed: what they did not react to."""
        if self.first_failure is not None:
            first = self.first_failure
            return f"did not exit within {grace:g} s after {first.name} {first.describe_exit()}"
        ended = [p for p in self.processes if p.exit_code is not None]
        if len(ended) == 2 and all(p.role in ("fluid", "structure") for p in ended):
            what = "both participants exited"
        else:
            what = " and ".join(p.name for p in ended) + " exited"
        return f"did not exit within {grace:g} s after {what}"

    def wait(self) -> None:
        """Watch until every process has exited; returns when none remains."""
        deadline = None      # when the survivors get SIGTERM
        deadline_grace = None
        kill_at = None       # when they get SIGKILL
        while True:
            self.poll()
            alive = self.running()
            if not alive:
                break
            now = time.monotonic()
            if self.interrupted is not None and kill_at is None:
                name = signal_name(self.interrupted)
                self.progress.message(f"pfsi: interrupted ({name}); stopping every process")
                self.terminate(alive, signal.SIGTERM, f"stopped by the launcher on {name}")
                kill_at = now + GRACE_AFTER_TERM_S
            if len(alive) < len(self.processes) and kill_at is None:
                failed = self.first_failure is not None
                grace = GRACE_AFTER_FAILURE_S if failed else GRACE_AFTER_SUCCESS_S
                if failed and all(p.role != "coupler" for p in alive):
                    grace = GRACE_WITHOUT_COUPLER_S
                if deadline is None or now + grace < deadline:
                    deadline, deadline_grace = now + grace, grace
            if deadline is not None and now >= deadline and kill_at is None:
                deadline_reason = self.waiting_reason(deadline_grace)
                names = " and ".join(p.name for p in alive)
                self.progress.message(f"pfsi: {names} {deadline_reason}; stopping "
                                      f"{'it' if len(alive) == 1 else 'them'} (SIGTERM, SIGKILL "
                                      f"{GRACE_AFTER_TERM_S:g} s later)")
                self.terminate(alive, signal.SIGTERM, deadline_reason)
                kill_at = now + GRACE_AFTER_TERM_S
            if kill_at is not None and now >= kill_at:
                self.terminate(alive, signal.SIGKILL)
                kill_at = now + 3600.0
            self.progress.tick()
            time.sleep(0.05)
        for process in self.processes:   # leave no grandchild behind either
            signal_group(process, signal.SIGKILL)
        for thread in self.threads:
            thread.join(timeout=2.0)
        for process in self.processes:
            if process.log is not None:
                process.log.close()
        self.progress.tick(force=True)
        self.progress.close()

    def outcome(self) -> tuple[int, str, str | None]:
        """(exit code, message, lost process name) from how the processes ended. A process the launcher had to
        stop without any other failure (it did not finish in time) is a lost participant too."""
        unexpected = [p for p in self.processes
                      if p.exit_code is not None and p.exit_code != 0 and not p.signaled_by_us]
        if self.interrupted is not None:
            return 128 + self.interrupted, f"interrupted by {signal_name(self.interrupted)}", None
        if not unexpected:
            stopped = [p for p in self.processes if p.signaled_by_us]
            if not stopped:
                return EXIT_OK, "", None
            culprit = self.driver() if self.driver() in stopped else stopped[0]
            return EXIT_LOST, f"{culprit.name} {culprit.describe_exit()}", culprit.name
        signaled = [p for p in unexpected if p.exit_code < 0]
        first = self.first_failure if self.first_failure in unexpected else unexpected[0]
        if signaled:
            lost = first if first in signaled else signaled[0]
            return EXIT_LOST, f"participant '{lost.name}' lost: {lost.describe_exit()}", lost.name
        codes = [p.exit_code for p in unexpected]
        for code in (EXIT_BAD_INPUT, EXIT_NUMERICAL):
            if code in codes:
                culprit = next(p for p in unexpected if p.exit_code == code)
                what = "bad input" if code == EXIT_BAD_INPUT else "numerical failure"
                return code, f"{what} reported by {culprit.name} (see logs/{culprit.name}.log)", None
        names = {p.name: p for p in self.processes}
        reported = next((n for n in self.lost_reports if n in names), None)
        if reported is not None:
            return EXIT_LOST, f"participant '{reported}' lost (stopped answering; see logs/)", reported
        lost = first
        if lost.exit_code == EXIT_LOST and lost.role != "coupler":   # a participant lost its coupler
            coupler = next((p for p in self.processes if p.role == "coupler"), None)
            lost = coupler if coupler is not None and coupler.exit_code != 0 else lost
        return EXIT_LOST, f"participant '{lost.name}' lost: {lost.describe_exit()}", lost.name


def driving_process(processes: list[Process]) -> Process:
    return next((p for p in processes if p.role == "coupler"), processes[0])


def read_component_summary(path: Path) -> tuple[dict[str, Any] | None, str | None]:
    """(summary, None) or (None, what is wrong: 'was not written', 'is not readable JSON ...')."""
    if not path.is_file():
        return None, "was not written"
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        return None, f"cannot be read ({error})"
    value = load_json_text(text)
    if not isinstance(value, dict):
        return None, "is not readable JSON (an object)"
    return value, None


def last_history_time(path: Path) -> float | None:
    """The last complete row's `time` of a history CSV; None without one."""
    table = read_csv(path)
    if table is None or "time" not in table[0] or not table[1]:
        return None
    column = table[0].index("time")
    for row in reversed(table[1]):
        try:
            return float(row[column])
        except ValueError:
            continue
    return None


def judge_end(outcome: tuple[int, str, str | None], processes: list[Process], out_dir: Path,
              t_end: float) -> tuple[int, str, str | None]:
    """The run's (exit code, message, lost) once every process has ended, from the runner's outcome and the
    driving process's outputs. `ok` needs more than exit codes: the driving process (the coupler, or the single
    solver) exited 0 by itself, wrote summary_<component>.json (readable JSON, status ok), and its history reached
    time.end (the last `time` within END_TOLERANCE t_end, or the summary's simulated_time_s says so). Otherwise:
    4 naming the driver when its summary is missing or unreadable, the code of its summary's status, 3 when it
    stopped before time.end. Another failure found by the runner is kept (the driver's missing summary added to
    its message when the driver is the one lost), unless it is only that the launcher had to stop processes
    after the driver's own end: then the driver's problem comes first."""
    code, message, lost = outcome
    if not processes:
        return outcome
    driver = driving_process(processes)
    file_name = f"summary_{driver.component}.json"
    summary, problem = read_component_summary(out_dir / file_name)
    driver_done = driver.exit_code == 0 and not driver.signaled_by_us
    only_stopped = code == EXIT_LOST and all(p.exit_code == 0 or p.signaled_by_us for p in processes)
    if code != EXIT_OK and not (driver_done and only_stopped):
        if lost == driver.name and problem is not None:
            message = f"{message}; {file_name} {problem}"
        return code, message, lost
    then = f"; then {message}" if code != EXIT_OK else ""
    if problem is not None:
        return EXIT_LOST, f"{driver.name} exited with code 0 but its {file_name} {problem}{then}", driver.name
    status = summary.get("status")
    if status != "ok":
        status_code = EXIT_OF_STATUS.get(status, EXIT_LOST)
        status_code = status_code if status_code in (EXIT_BAD_INPUT, EXIT_NUMERICAL) else EXIT_LOST
        return status_code, (f"{driver.name} exited with code 0 but its {file_name} says status "
                             f"{json.dumps(status)}{then}"), driver.name if status_code == EXIT_LOST else None
    reached_at = t_end * (1.0 - END_TOLERANCE)
    last = last_history_time(out_dir / f"history_{driver.component}.csv")
    claimed = summary.get("simulated_time_s")
    if not ((last is not None and last >= reached_at) or (is_number(claimed) and claimed >= reached_at)):
        stopped = last if last is not None else claimed if is_number(claimed) else None
        where = f"at t = {stopped:.9g} s" if stopped is not None else "without any history row"
        return EXIT_NUMERICAL, (f"the run stopped {where}, before time.end = {t_end:g} s ({driver.name} exited "
                                f"with code 0 and wrote {file_name} with status ok){then}"), None
    return code, message, lost


# ----------------------------------------------------------------------------------------------------------
# Outputs
# ----------------------------------------------------------------------------------------------------------

SHARED_COLUMNS = ("time", "step", "dt")


def read_csv(path):
    if not path.is_file():
        return None
    with open(path, newline="", encoding="utf-8") as f:
        rows = [row for row in csv.reader(f) if row]
    if not rows:
        return None
    header, body = rows[0], rows[1:]
    return header, [r for r in body if len(r) == len(header)]   # a row cut by a kill is dropped


def join_histories(out_dir, components, t_end):
    """history.csv: the components' rows joined per accepted step. The first component (coupling when coupled)
    defines the steps; others are matched on `time` (within 1e-9 t_end) or by row order without a time column.
    time/step/dt are kept once; other repeated names are prefixed with the component ("fluid_iterations")."""
    tables = [(c, read_csv(out_dir / f"history_{c}.csv")) for c in components]
    tables = [(c, t) for c, t in tables if t is not None]
    if not tables:
        return None
    counts = {}
    for _, (header, _) in tables:
        for name in header:
            counts[name] = counts.get(name, 0) + 1
    header_out, sources = [], []
    for index, (component, (header, _)) in enumerate(tables):
        for column, name in enumerate(header):
            if name in SHARED_COLUMNS and counts[name] > 1:
                if any(name == h for h in header_out):
                    continue
                header_out.append(name)
            else:
                header_out.append(f"{component}_{name}" if counts[name] > 1 else name)
            sources.append((index, column))
    tolerance = 1e-9 * t_end
    base_header, base_rows = tables[0][1]
    matched = []   # per table: row index for each base row (or None)
    base_time = base_header.index("time") if "time" in base_header else None
    for _, (header, rows) in tables:
        if base_time is None or "time" not in header:
            matched.append([i if i < len(rows) else None for i in range(len(base_rows))])
            continue
        column, cursor, picks = header.index("time"), 0, []
        for base_row in base_rows:
            t = float(base_row[base_time])
            while cursor < len(rows) and float(rows[cursor][column]) < t - tolerance:
                cursor += 1
            hit = cursor < len(rows) and abs(float(rows[cursor][column]) - t) <= tolerance
            picks.append(cursor if hit else None)
        matched.append(picks)
    write_units(out_dir / "history_units.json", header_out)
    for component, (header, _) in tables:
        write_units(out_dir / f"history_{component}_units.json", header)
    with open(out_dir / "history.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(header_out)
        for i in range(len(base_rows)):
            row = []
            for table, column in sources:
                pick = matched[table][i]
                row.append(tables[table][1][1][pick][column] if pick is not None else "")
            writer.writerow(row)
    last_time = float(base_rows[-1][base_time]) if base_rows and base_time is not None else 0.0
    steps = sum(1 for r in base_rows if float(r[base_time]) > 0.0) if base_time is not None else len(base_rows)
    return {"steps": steps, "simulated_time_s": last_time, "header": header_out,
            "coupling_iterations": coupling_iterations(tables)}


def write_units(path, header):
    """history_units.json beside a history CSV: {column: SI unit} in the header's order ("1" dimensionless, "?"
    undeclared; the table is tools/pfsi_launcher/units.py)."""
    path.write_text(json.dumps(units_of(header), indent=1) + "\n", encoding="utf-8")


def coupling_iterations(tables):
    for component, (header, rows) in tables:
        if component == "coupling" and "iterations" in header:
            column = header.index("iterations")
            return [float(r[column]) for r in rows]
    return None


def read_json(path: Path) -> dict[str, Any] | None:
    """A JSON object another program wrote; None when missing, unreadable, too deep or not an object."""
    try:
        value = load_json_text(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError):
        return None
    return value if isinstance(value, dict) else None


def write_json(path, value):
    tmp = path.with_suffix(".json.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(value, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)


def build_summary(base, out_dir, processes, history):
    """summary.json (docs/launcher.md): the launcher's fields + every component's metrics and the coupling stats."""
    summary = dict(base)
    summary["steps"] = history["steps"] if history else 0
    summary["simulated_time_s"] = history["simulated_time_s"] if history else 0.0
    metrics, components = {}, {}
    for index, process in enumerate(sorted(processes, key=lambda p: p.role != "coupler")):
        component = read_json(out_dir / f"summary_{process.component}.json")
        steps = component.get("steps") if component else None
        if index == 0 and isinstance(steps, int) and not isinstance(steps, bool):
            summary["steps"] = steps   # the driving process counts its accepted steps best
        components[process.component] = {"process": process.name, "exit_code": process.exit_code,
                                         "status": component.get("status") if component else None}
        if index == 0:   # the driving process's build (docs/launcher.md "Versions")
            version = component.get("version") if component else None
            if not isinstance(version, dict) and process.builtin and process.command:
                from pfsi_launcher.version import executable_version
                version = executable_version(Path(process.command[0]))
            if isinstance(version, dict):
                summary["version"] = version
        if component is None:
            continue
        for key, value in (component.get("metrics") or {}).items():
            metrics[key if key not in metrics else f"{process.component}_{key}"] = value
        if process.component == "coupling" and isinstance(component.get("coupling"), dict):
            summary["coupling"] = component["coupling"]
    if any(p.role == "coupler" for p in processes) and "coupling" not in summary:
        iterations = history.get("coupling_iterations") if history else None
        summary["coupling"] = {
            "iterations_mean": sum(iterations) / len(iterations) if iterations else None,
            "iterations_max": max(iterations) if iterations else None,
            "converged_all": None,
            "note": "summary_coupling.json missing: iterations from history_coupling.csv",
        }
    summary["metrics"] = metrics
    summary["components"] = components
    summary["dt_cuts"] = merge_dt_cuts(out_dir, processes)
    return summary


def merge_dt_cuts(out_dir, processes):
    """Every dt cut of the run, by time: a standalone solver's own (summary_fluid.json `dt_cuts`: rejected attempts
    and CFL reductions; summary_solid.json `dt_cuts`) and the coupler's (its `coupling.dt_cuts`: who failed and
    why; the participants list none of their own in a coupled run). Each entry: time, dt_before,
    dt_after, process, reason (short code: picard_not_converged, newton_not_converged, coupling_not_converged,
    inverted_element, not_finite, linear_solve_failed, cfl), detail (the solver's message); CFL entries also give
    the number of consecutive steps they cover (`steps`)."""
    cuts = []
    for process in processes:
        component = read_json(out_dir / f"summary_{process.component}.json")
        if component is None:
            continue
        raw = component.get("dt_cuts")
        if process.component == "coupling" and isinstance(component.get("coupling"), dict):
            raw = component["coupling"].get("dt_cuts")
        for cut in raw if isinstance(raw, list) else []:
            if not isinstance(cut, dict):
                continue
            before = cut.get("dt_before", cut.get("dt"))
            entry = {"time": cut.get("time"), "dt_before": before,
                     "dt_after": cut.get("dt_after", 0.5 * before if is_number(before) else None),
                     "process": cut.get("process", process.name),
                     "reason": cut.get("code") or cut.get("reason"), "detail": cut.get("reason", "")}
            if "steps" in cut:
                entry["steps"] = cut["steps"]
            cuts.append(entry)
    cuts.sort(key=lambda c: c["time"] if is_number(c["time"]) else 0.0)
    return cuts


def print_conservation(budgets):
    """The fluid's raw budgets (summary.json metrics.conservation, docs/fluid.md "Budgets") on one line."""
    if not isinstance(budgets, dict):
        return

    def percent(key, sign=""):
        value = budgets.get(key)
        return f"{100 * value:{sign}.3g} %" if is_number(value) else "?"

    through = budgets.get("particles_through_walls")
    sys.stderr.write(f"pfsi: conservation: mass drift max {percent('mass_drift_max')}, area created by remeshing "
                     f"{percent('area_created_by_remeshing')}, momentum budget x {percent('momentum_budget_x', '+')}, "
                     f"y {percent('momentum_budget_y', '+')}, energy budget {percent('energy_budget', '+')}, "
                     f"particles through walls {through if is_number(through) else '?'}\n")


def print_dt_cuts(cuts, limit=20):
    """One line per dt cut (time, dt before -> after, process, reason), the first `limit` of them."""
    if not cuts:
        return

    def number(value, digits):
        return f"{value:.{digits}g}" if is_number(value) else "?"

    sys.stderr.write(f"pfsi: {len(cuts)} dt cut(s):\n")
    for cut in cuts[:limit]:
        steps = cut.get("steps", 1)
        steps = f" over {steps} steps" if is_number(steps) and steps > 1 else ""
        sys.stderr.write(f"  t = {number(cut['time'], 6)} s: dt {number(cut['dt_before'], 3)} -> "
                         f"{number(cut['dt_after'], 3)} s, "
                         f"{cut['process']}: {cut['reason']}{steps}\n")
    if len(cuts) > limit:
        sys.stderr.write(f"  ... and {len(cuts) - limit} more (summary.json dt_cuts)\n")


def plot(out_dir: Path, t_end: float, interrupt: Interrupt | None = None) -> None:
    """PNG plots of history.csv (tools/plot_history.py) and, when the fluid wrote fluid.pvd, particle snapshots
    coloured by pressure at t = 0, a quarter, half, three quarters and the end of the run (tools/plot_particles.py;
    with the structure drawn in coupled runs).
    A failure is a warning, never a failed run."""
    commands = [[sys.executable, str(ROOT / "tools" / "plot_history.py"), str(out_dir / "history.csv"),
                 "--out", str(out_dir)]]
    if (out_dir / "fluid.pvd").exists():
        times = ",".join(f"{f * t_end:.6g}" for f in (0.0, 0.25, 0.5, 0.75, 1.0))
        commands.append([sys.executable, str(ROOT / "tools" / "plot_particles.py"), str(out_dir),
                         "--times", times, "--field", "pressure"])
    for command in commands:
        try:
            returncode, _, stderr = run_child(command, 300.0, interrupt)
            if stderr.strip():
                sys.stderr.write(stderr)
            if returncode != 0:
                sys.stderr.write("pfsi: warning: plotting failed; the run itself is fine\n")
        except (OSError, ChildTimeout) as error:
            sys.stderr.write(f"pfsi: warning: plotting failed ({error or 'timeout'}); the run itself is fine\n")


def report(scene: dict[str, Any], scene_path: Path, out_dir: Path, coupled: bool,
           interrupt: Interrupt | None = None) -> None:
    """Case metrics and physical checks (tools/coupled_report.py) merged into summary.json: the `report` block's
    peaks and reference plot, and for coupled runs the interface-work and energy checks. A failure is a warning."""
    block = scene.get("report") or {}
    if not block and not coupled:
        return
    command = [sys.executable, str(ROOT / "tools" / "coupled_report.py"), str(out_dir)]
    for column in block.get("peaks", []):
        command += ["--peak", column]
    for column in block.get("permanent", []):
        command += ["--permanent", column]
    if "plot_column" in block:
        command += ["--plot", str(out_dir / f"{block['plot_column']}.png"), "--column", block["plot_column"]]
    if "reference" in block:
        command += ["--reference", str((scene_path.parent / block["reference"]).resolve())]
    try:
        returncode, _, stderr = run_child(command, 300.0, interrupt)
        if returncode != 0:
            sys.stderr.write(stderr + "pfsi: warning: the case report failed; the run itself is fine\n")
    except (OSError, ChildTimeout) as error:
        sys.stderr.write(f"pfsi: warning: the case report failed ({error or 'timeout'}); the run itself is "
                         "fine\n")


def clear_for_restart(out_dir, components):
    """A restart keeps what the processes resume (history_<c>.csv, <c>.pvd, the frames, the checkpoints, the
    logs, appended to) and removes what the launcher rebuilds at the end (joined history, summaries, plots)."""
    names = ["history.csv", "history_units.json", "summary.json"]
    for c in components:
        names += [f"history_{c}_units.json", f"summary_{c}.json"]
    for name in names:
        (out_dir / name).unlink(missing_ok=True)
    for pattern in ("history*.png", "particles_*.png"):
        for path in out_dir.glob(pattern):
            path.unlink()
    (out_dir / "logs").mkdir(exist_ok=True)


def clear_previous(out_dir, components):
    """Remove files a previous run of these components left, so that nothing stale is merged."""
    names = ["history.csv", "history_units.json", "summary.json"]
    for c in components:
        names += [f"history_{c}.csv", f"history_{c}_units.json", f"summary_{c}.json", f"{c}.pvd"]
    for name in names:
        (out_dir / name).unlink(missing_ok=True)
    for c in components:
        for path in out_dir.glob(f"{c}_[0-9]*.vtu"):
            path.unlink()
    for pattern in ("history*.png", "particles_*.png"):
        for path in out_dir.glob(pattern):
            path.unlink()
    shutil.rmtree(out_dir / "logs", ignore_errors=True)
    shutil.rmtree(out_dir / CHECKPOINT_FOLDER, ignore_errors=True)


# ----------------------------------------------------------------------------------------------------------
# Main
# ----------------------------------------------------------------------------------------------------------

def parse_arguments(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="run_case", description="Run one pfsi scene (docs/launcher.md).")
    parser.add_argument("scene", nargs="?", help=f"scene JSON file (default {DEFAULT_SCENE.relative_to(ROOT)})")
    parser.add_argument("--out", help="output folder (default out/<scene name>/)")
    parser.add_argument("--bin-dir", help="folder of the executables (default $PFSI_BIN_DIR or build/bin)")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument("--transport", choices=("ipc", "tcp"), default="ipc",
                        help="how the coupler reaches the participants: ipc (Unix domain sockets in a fresh folder "
                             "under /tmp, default) or tcp (loopback ports, or those of --bind-address)")
    parser.add_argument("--bind-address", type=bind_address, metavar="ADDR",
                        help="with --transport tcp: the IPv4 address of this host the participants bind and the "
                             "coupler connects to (default 127.0.0.1); written with the ports to DIR/endpoints.json")
    parser.add_argument("--progress-interval", type=float, default=10.0,
                        help="seconds between progress lines when stderr is not a terminal (default 10)")
    parser.add_argument("--force", action="store_true",
                        help="run even when the solvers' estimates exceed the available memory or their own limits "
                             "(forwarded to fluid_pfem, solid_fem, coupler and the mocks)")
    parser.add_argument("--checkpoint-every", type=int, metavar="N",
                        help="write a checkpoint of every process after every N accepted steps into "
                             "OUT/checkpoints (docs/restart.md)")
    parser.add_argument("--restart", metavar="DIR",
                        help="continue the run whose output folder is DIR from its newest complete checkpoint "
                             "(DIR/checkpoints); the scene and the options are the first run's")
    parser.add_argument("--version", action="store_true",
                        help="print the pfsi version, the checkout's git describe and each executable's --version "
                             "(version, commit, build type, compiler, flags), and exit")
    args = parser.parse_args(argv)
    if args.checkpoint_every is not None and args.checkpoint_every < 1:
        parser.error(f"--checkpoint-every: expected a number of steps >= 1, got {args.checkpoint_every}")
    if args.restart and (args.scene or args.out):
        parser.error("--restart DIR: the scene and the output folder are those of the run in DIR "
                     "(give neither a scene nor --out)")
    if args.version:
        from pfsi_launcher.version import version_report
        bin_dir = Path(args.bin_dir or os.environ.get("PFSI_BIN_DIR") or ROOT / "build" / "bin").resolve()
        sys.stdout.write(version_report(ROOT, bin_dir))
        sys.exit(0)
    return args


class Launch:
    """One launcher run, from the command line to the exit code. Every end writes summary.json (bad input,
    failures, interrupts, a launcher error), except into an output folder that another live run holds."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.restart_info = read_restart_info(Path(args.restart)) if args.restart else None
        if self.restart_info is not None:
            args.scene, args.out = self.restart_info["scene_file"], args.restart
            for key in ("transport", "bind_address", "force"):
                setattr(args, key, self.restart_info.get(key, getattr(args, key)))
            if args.checkpoint_every is None:
                args.checkpoint_every = self.restart_info.get("checkpoint_every")
        self.args = args
        self.started_at = time.monotonic()
        self.started_unix = time.time()
        self.interrupt = Interrupt()
        self.scene_path = Path(args.scene).resolve() if args.scene else DEFAULT_SCENE
        self.bin_dir = Path(args.bin_dir or os.environ.get("PFSI_BIN_DIR") or ROOT / "build" / "bin").resolve()
        self.out_dir = Path(args.out).resolve() if args.out else ROOT / "out" / self.scene_path.stem
        self.base: dict[str, Any] = {
            "scene": self.scene_path.stem, "scene_file": str(self.scene_path), "status": "bad_input",
            "exit_code": EXIT_BAD_INPUT, "message": "", "effects": [], "processes": [],
            "output_dir": str(self.out_dir), "launcher_pid": os.getpid(), "started_at": iso_time(self.started_unix)}
        self.lock: OutputLock | None = None
        self.processes: list[Process] = []
        self.runner: Runner | None = None

    # -- the output folder ------------------------------------------------------------------------------------

    def take_lock(self) -> None:
        """Lock the output folder (FolderBusy when another run holds it); note a previous run that was killed."""
        if self.lock is not None:
            return
        self.lock = OutputLock.acquire(self.out_dir, str(self.scene_path), self.started_unix)
        message = self.lock.previous_message()
        if message:
            sys.stderr.write(f"pfsi: note: {message}\n")
            previous = self.lock.previous or {}
            self.base["previous_run"] = {"launcher_pid": previous.get("pid"),
                                         "started_at": previous.get("started_at"),
                                         "scene": previous.get("scene"), "message": message}

    def write_summary(self, summary: dict[str, Any]) -> None:
        try:
            self.take_lock()
        except FolderBusy as busy:
            sys.stderr.write(f"pfsi: warning: summary.json not written: {busy}\n")
            return
        except OSError as error:
            sys.stderr.write(f"pfsi: warning: cannot write {self.out_dir / 'summary.json'}: {error}\n")
            return
        try:
            write_json(self.out_dir / "summary.json", summary)
        except OSError as error:
            sys.stderr.write(f"pfsi: warning: cannot write {self.out_dir / 'summary.json'}: {error}\n")

    def finish_before_start(self, code: int, message: str) -> int:
        """summary.json for an end before any process started (bad input, an interrupt during the checks)."""
        self.base.update({"status": STATUS_OF_EXIT.get(code, "interrupted"), "exit_code": code, "message": message,
                          "wall_time_s": time.monotonic() - self.started_at})
        self.write_summary(build_summary(self.base, self.out_dir, [], None))
        return code

    def finish_error(self, error: BaseException) -> int:
        """A launcher bug: stop every process, still write summary.json, exit 1."""
        if self.runner is not None:
            self.runner.terminate(self.runner.running(), signal.SIGKILL, "stopped: the launcher failed")
        message = f"launcher error: {type(error).__name__}: {error}"
        sys.stderr.write(f"pfsi: {message}\n")
        return self.finish_before_start(EXIT_LAUNCHER_ERROR, message)

    def close(self) -> None:
        """On every end the launcher survives: the socket folder and the output folder lock go."""
        if self.runner is not None:
            self.runner.cleanup()
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    # -- the phases -------------------------------------------------------------------------------------------

    def check_estimates(self) -> None:
        """Show the --check estimates, refuse when their memory exceeds MemAvailable (unless --force)."""
        text = describe_estimates(self.processes)
        if text is None:
            return
        available = memory_available()
        self.base["estimates"] = {p.name: p.estimate for p in self.processes if p.estimate is not None}
        self.base["memory_available_bytes"] = available
        sys.stderr.write(f"pfsi: estimate: {text}"
                         + (f"; {byte_size(available)} of memory available" if available is not None else "")
                         + "\n")
        try:
            check_memory(self.processes, False, available)
        except BadInput:
            if not self.args.force:
                raise
            sys.stderr.write("pfsi: warning: the estimates exceed the available memory; running anyway (--force)\n")

    def run(self) -> int:
        if self.args.bind_address is not None and self.args.transport != "tcp":
            sys.stderr.write("pfsi: bad input: --bind-address: needs --transport tcp (ipc sockets are files)\n")
            return EXIT_BAD_INPUT
        for folder, pid in remove_stale_socket_dirs():
            sys.stderr.write(f"pfsi: removed the stale socket folder {folder} (its launcher, pid {pid}, is gone)\n")
        try:
            scene = load_scene(self.scene_path, self.args.scene is None)
            name, timing = validate_top_level(scene)
            self.base["scene"] = name
            if not self.args.out:
                self.out_dir = ROOT / "out" / name
                self.base["output_dir"] = str(self.out_dir)
            self.interrupt.raise_if_set()
            try:
                self.take_lock()   # before anything in the folder is touched
            except OSError as error:
                sys.stderr.write(f"pfsi: bad input: --out: cannot prepare the output folder {self.out_dir}: "
                                 f"{error}\n")
                return EXIT_BAD_INPUT
            self.base["effects"] = compute_effects(scene)
            self.processes = plan_processes(scene, self.bin_dir)
            if os.environ.get("PFSI_SCENE_SCHEMA") != "off":   # "off": tests whose fake executables read other keys
                try:   # every key against the scene's JSON Schema (docs/scene-keywords.md), before the solvers' checks
                    validate_schema(scene)
                except SchemaError as error:
                    raise BadInput(str(error)) from None
            for process in self.processes:
                self.interrupt.raise_if_set()
                run_check(process, self.scene_path, self.args.force, self.interrupt)
            compare_interfaces(scene, self.processes)
            self.check_estimates()
            self.interrupt.raise_if_set()
        except FolderBusy as busy:   # the other run's files stay untouched: no summary.json either
            sys.stderr.write(f"pfsi: bad input: {busy}\n")
            return EXIT_BAD_INPUT
        except BadInput as error:
            sys.stderr.write(f"pfsi: bad input: {error}\n")
            return self.finish_before_start(EXIT_BAD_INPUT, str(error))
        except RecursionError:   # defensive: the depth limit keeps every walk of the scene shallow
            message = f"scene: nested too deeply to process (at most {MAX_NESTING_DEPTH} levels)"
            sys.stderr.write(f"pfsi: bad input: {message}\n")
            return self.finish_before_start(EXIT_BAD_INPUT, message)
        except Interrupted as interrupted:
            what = f"interrupted by {signal_name(interrupted.signum)} while checking the scene; nothing was started"
            sys.stderr.write(f"pfsi: {what}\n")
            return self.finish_before_start(128 + interrupted.signum, what)
        return self.run_processes(scene, name, float(timing["end"]))

    def run_processes(self, scene: dict[str, Any], name: str, t_end: float) -> int:
        out_dir, processes = self.out_dir, self.processes
        components = [p.component for p in sorted(processes, key=lambda p: p.role != "coupler")]
        try:
            if self.restart_info is not None:
                if not all(p.builtin for p in processes):
                    raise BadInput("--restart: only runs of fluid_pfem, solid_fem and coupler restart (a custom "
                                   "participant must announce checkpoints, docs/restart.md)")
                clear_for_restart(out_dir, components)
            else:
                clear_previous(out_dir, components)
                (out_dir / "logs").mkdir()
                if self.args.checkpoint_every:
                    write_restart_info(out_dir, self.scene_path, self.args)
        except BadInput as error:
            sys.stderr.write(f"pfsi: bad input: {error}\n")
            return self.finish_before_start(EXIT_BAD_INPUT, str(error))
        except OSError as error:
            message = f"--out: cannot prepare the output folder {out_dir}: {error}"
            sys.stderr.write(f"pfsi: bad input: {message}\n")
            return self.finish_before_start(EXIT_BAD_INPUT, message)
        progress = Progress(t_end, self.args.progress_interval)
        runner = Runner(processes, progress, self.args.transport, self.args.bind_address)
        runner.checkpoint_every = self.args.checkpoint_every or 0
        runner.restart = self.restart_info is not None
        if runner.restart:
            self.base["restarted_from"] = self.restart_info["checkpoint"]
        runner.interrupted = self.interrupt.signum   # a signal between the checks and now
        self.runner = runner
        self.interrupt.runner = runner
        progress.message(f"pfsi: {name}: starting {', '.join(p.name for p in processes)}; "
                         f"effects: {', '.join(self.base['effects']) or 'none'}; output in {out_dir}")
        try:
            runner.start(self.scene_path, out_dir, self.args.force)
            runner.wait()
        except BaseException:
            runner.terminate(runner.running(), signal.SIGKILL, "stopped: the launcher failed")
            raise
        finally:
            runner.cleanup()
        self.interrupt.runner = None

        code, message, lost = judge_end(runner.outcome(), processes, out_dir, t_end)
        history = join_histories(out_dir, components, t_end)
        self.base.update({"status": STATUS_OF_EXIT.get(code, "interrupted"), "exit_code": code, "message": message,
                          "processes": [p.name for p in processes],
                          "wall_time_s": time.monotonic() - self.started_at,
                          "exit_codes": {p.name: p.exit_code for p in processes}})
        if lost:
            self.base["lost_participant"] = lost
        summary = build_summary(self.base, out_dir, processes, history)
        self.write_summary(summary)
        print_dt_cuts(summary["dt_cuts"])
        print_conservation(summary["metrics"].get("conservation"))
        try:
            if history:
                report(scene, self.scene_path, out_dir, runner.coupled(), self.interrupt)
            if history and not self.args.no_plots:
                plot(out_dir, t_end, self.interrupt)
        except Interrupted as interrupted:
            sys.stderr.write(f"pfsi: interrupted by {signal_name(interrupted.signum)}: the case report and plots "
                             "were not finished (summary.json is complete)\n")
        if code == EXIT_OK:
            sys.stderr.write(f"pfsi: {name}: done in {time.monotonic() - self.started_at:.1f} s, "
                             f"{history['steps'] if history else 0} steps; output in {out_dir}\n")
        else:
            sys.stderr.write(f"pfsi: {name}: {message} (exit {code}); logs in {out_dir / 'logs'}\n")
        return code


def main(argv: list[str]) -> int:
    args = parse_arguments(argv)
    try:
        launch = Launch(args)
    except RestartError as error:
        sys.stderr.write(f"pfsi: bad input: {error}\n")
        return EXIT_BAD_INPUT
    launch.interrupt.install()   # before the checks: a signal never leaves a child behind
    try:
        return launch.run()
    except Exception as error:   # a launcher bug (RecursionError included): still a summary, no process left
        traceback.print_exc()
        return launch.finish_error(error)
    finally:
        launch.close()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
