"""Issue 20, restart (docs/restart.md): `./run_case SCENE --out DIR --checkpoint-every N` and
`./run_case --restart DIR`. A run killed with SIGKILL at any moment (the launcher and every process of the run at
once) and restarted, as often as it takes, ends with a history.csv byte-identical to an unbroken run: standalone
(bird_rigid_plate_coarse: the fluid alone), coupled (light_gate: fluid_pfem, solid_fem and the coupler, Aitken) and
the structure alone with plasticity (solid_plastic_punch). Checkpointing itself changes no byte of the history."""

import json
import os
import random
import signal
import subprocess
import time
import unittest
from pathlib import Path

import pfsi_testing as t

BIN = Path(os.environ.get("PFSI_BIN_DIR") or t.ROOT / "build" / "bin")
CASES = t.ROOT / "cases"
OUTPUTS = ("history.csv",)


def launcher(*args):
    return [t.PYTHON, str(t.LAUNCHER), *args, "--no-plots", "--progress-interval", "1"]


def run(*args, timeout=300):
    return subprocess.run(launcher(*args), capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL)


def complete(out_dir):
    return sorted((out_dir / "checkpoints").glob("step-*/COMPLETE"))


def kill_run(popen, out_dir):
    """SIGKILL the launcher and every process of its run at once (each child has its own session)."""
    pids = set(t.pids_mentioning(str(out_dir))) | {popen.pid}
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    popen.wait(timeout=30)
    t.wait_for(lambda: not t.pids_mentioning(str(out_dir)), 10)


def killed_after(args, out_dir, delay, min_checkpoints=1, timeout=120):
    """Start the launcher, wait for `min_checkpoints` complete checkpoints, then `delay` s more, kill it all.
    Returns False when the run ended by itself first."""
    popen = subprocess.Popen(launcher(*args), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             stdin=subprocess.DEVNULL)
    reached = t.wait_for(lambda: len(complete(out_dir)) >= min_checkpoints or popen.poll() is not None, timeout,
                         interval=0.002)
    assert reached, "no checkpoint within the timeout"
    time.sleep(delay)
    ended = popen.poll() is not None
    kill_run(popen, out_dir)
    return not ended


class RestartIsBitwise(unittest.TestCase):
    """kill -9 at random moments (seeded), restart until done; compare every history byte."""

    CASES = (("bird_rigid_plate_coarse", 100, (0.0, 0.4)),   # 823 steps, fluid alone
             ("light_gate", 5, (0.0, 0.25)),                  # 50 coupled steps, three processes
             ("solid_plastic_punch", 2, (0.0, 0.05)))         # 11 steps, J2 plasticity, solid alone

    @classmethod
    def setUpClass(cls):
        cls.reference = {}
        for name, every, _ in cls.CASES:
            plain = t.fresh_dir(f"restart_{name}_plain")
            result = run(str(CASES / f"{name}.json"), "--out", str(plain))
            assert result.returncode == 0, result.stderr
            cls.reference[name] = plain

    def test_checkpointing_changes_no_byte(self):
        for name, every, _ in self.CASES:
            with self.subTest(scene=name):
                out = t.fresh_dir(f"restart_{name}_checkpointed")
                result = run(str(CASES / f"{name}.json"), "--out", str(out), "--checkpoint-every", str(every))
                self.assertEqual(result.returncode, 0, result.stderr)
                self.assertTrue(complete(out), "no checkpoint was written")
                self.assertLessEqual(len(complete(out)), 2, "only the newest two checkpoints are kept")
                for f in OUTPUTS + tuple(p.name for p in self.reference[name].glob("history_*.csv")):
                    self.assertEqual((out / f).read_bytes(), (self.reference[name] / f).read_bytes(), f)

    def test_killed_at_random_moments_and_restarted(self):
        rng = random.Random(20261222)
        for name, every, (low, high) in self.CASES:
            for round_ in range(3):
                with self.subTest(scene=name, round=round_):
                    out = t.fresh_dir(f"restart_{name}_killed_{round_}")
                    scene = str(CASES / f"{name}.json")
                    killed_after([scene, "--out", str(out), "--checkpoint-every", str(every)], out,
                                 rng.uniform(low, high))
                    # The restart itself may be killed too (round 1), then restarted again.
                    if round_ == 1:
                        killed_after(["--restart", str(out)], out, rng.uniform(0, high / 2))
                    result = run("--restart", str(out))
                    self.assertEqual(result.returncode, 0, result.stderr)
                    summary = json.loads((out / "summary.json").read_text())
                    self.assertEqual(summary["status"], "ok")
                    self.assertIn("restarted_from", summary)
                    for f in OUTPUTS + tuple(p.name for p in self.reference[name].glob("history_*.csv")):
                        self.assertEqual((out / f).read_bytes(), (self.reference[name] / f).read_bytes(),
                                         f"{f} after a kill -9 and restart differs from the unbroken run")
                    pvd = [p.name for p in self.reference[name].glob("*.pvd")]
                    for f in pvd:   # the same frames at the same times (the files differ only in their names' list)
                        self.assertEqual(frame_times(out / f), frame_times(self.reference[name] / f), f)


def frame_times(pvd):
    import re
    return re.findall(r'timestep="([^"]+)" group="" part="0" file="([^"]+)"', pvd.read_text())


class BadRestarts(unittest.TestCase):
    def test_a_folder_without_checkpoints_is_refused_naming_it(self):
        out = t.fresh_dir("restart_none")
        result = run("--restart", str(out))
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("--restart", result.stderr)
        self.assertIn("--checkpoint-every", result.stderr)

    def test_restart_with_a_scene_or_out_is_refused(self):
        result = run(str(CASES / "light_gate.json"), "--restart", str(t.fresh_dir("restart_both")))
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("--restart DIR", result.stderr)

    def test_a_corrupt_checkpoint_is_refused_naming_the_file(self):
        out = t.fresh_dir("restart_corrupt")
        result = run(str(CASES / "light_gate.json"), "--out", str(out), "--checkpoint-every", "20")
        self.assertEqual(result.returncode, 0, result.stderr)
        newest = complete(out)[-1].parent
        path = newest / "fluid.ckp"
        data = bytearray(path.read_bytes())
        data[len(data) // 2] ^= 0xFF
        path.write_bytes(bytes(data))
        history = (out / "history_fluid.csv").read_bytes()
        result = run("--restart", str(out))
        self.assertNotEqual(result.returncode, 0)
        log = (out / "logs" / "fluid_pfem.log").read_text()
        self.assertIn("fluid.ckp", log)
        self.assertIn("checksum", log)
        self.assertEqual((out / "history_fluid.csv").read_bytes(), history, "a refused restart keeps the history")

    def test_a_checkpoint_of_another_scene_is_refused(self):
        out = t.fresh_dir("restart_other_scene")
        result = run(str(CASES / "bird_rigid_plate_coarse.json"), "--out", str(out), "--checkpoint-every", "200")
        self.assertEqual(result.returncode, 0, result.stderr)
        other = t.fresh_dir("restart_other_scene_run")
        result = subprocess.run([str(BIN / "fluid_pfem"), "--scene", str(CASES / "water_jet_rigid_wall.json"),
                                 "--out", str(other), "--restart", str(out / "checkpoints")],
                                capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("another scene", result.stderr)


if __name__ == "__main__":
    unittest.main()
