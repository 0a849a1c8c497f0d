"""Failures with real processes: a participant killed (SIGKILL) or crashing mid-run, Ctrl-C/SIGTERM to the
launcher while a participant hangs, a failed SOLVE (dt cut and recovery) and a failure that persists (numerical
failure). Each checks the exit code, the summary, that no process of the run remains, and that the history rows
accepted before the failure remain."""

import os
import signal
import subprocess
import threading
import time
import unittest

from pfsi_testing import fresh_dir, launcher_command, monolithic_displacements, pids_mentioning, read_rows, \
    read_summary, run_launcher, scene, wait_for, write_scene

REPORT_DEADLINE_S = 5.0


class LauncherRun:
    """A launcher started in the background, its stderr lines recorded with their arrival time."""

    def __init__(self, test, case, content):
        folder = fresh_dir(f"failures/{case}")
        self.out = folder / "out"
        self.process = subprocess.Popen(launcher_command(write_scene(content, folder), self.out),
                                        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self.lines = []
        self.reader = threading.Thread(target=self.read, daemon=True)
        self.reader.start()
        test.addCleanup(self.kill_leftovers)

    def kill_leftovers(self):
        """Cleanup after a failed assertion: nothing of this run may keep running."""
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()
        for pid in pids_mentioning(str(self.out)):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

    def read(self):
        for line in self.process.stderr:
            self.lines.append((time.monotonic(), line.rstrip("\n")))

    def wait(self, timeout=30.0):
        code = self.process.wait(timeout=timeout)
        self.reader.join(timeout=5.0)
        self.process.stderr.close()
        return code

    def stderr(self):
        return "\n".join(line for _, line in self.lines)

    def first_line_after(self, since, *words):
        return next((t for t, line in self.lines if t >= since and all(w in line for w in words)), None)

    def history_rows(self, component):
        return read_rows(self.out / f"history_{component}.csv")

    def pid_of(self, executable):
        return next(pid for pid, cmdline in pids_mentioning(str(self.out)).items()
                    if cmdline.split(" ")[0].endswith("/" + executable))


class Failures(unittest.TestCase):
    def assert_nothing_left(self, run):
        left = pids_mentioning(str(run.out))
        self.assertEqual(left, {}, f"processes left behind: {left}")

    def test_killed_participant_is_reported_by_name_and_the_run_stops_with_exit_4(self):
        for victim in ("mock_fluid", "coupler"):
            with self.subTest(victim=victim):
                content = scene(name=f"kill_{victim}", time={"end": 100.0}, structure={"solve_delay": 0.005})
                run = LauncherRun(self, f"kill_{victim}", content)
                self.assertTrue(wait_for(lambda: len(run.history_rows("coupling")) >= 3, 30.0), run.stderr())
                pid = run.pid_of(victim)
                killed_at = time.monotonic()   # before the kill: the report may arrive before os.kill returns
                os.kill(pid, signal.SIGKILL)
                accepted = len(run.history_rows("coupling"))
                self.assertEqual(run.wait(), 4, run.stderr())
                stopped_after = time.monotonic() - killed_at
                reported = run.first_line_after(killed_at, victim, "SIGKILL")
                self.assertIsNotNone(reported, run.stderr())
                print(f"\n{victim} killed: launcher reported it after {reported - killed_at:.3f} s, "
                      f"every process gone after {stopped_after:.2f} s")
                self.assertLess(reported - killed_at, REPORT_DEADLINE_S)
                if victim == "mock_fluid":   # the coupler names the lost participant too, through its heartbeat
                    coupler_report = run.first_line_after(killed_at, "[coupler]", "mock_fluid", "lost")
                    self.assertIsNotNone(coupler_report, run.stderr())
                    print(f"coupler reported {victim} lost after {coupler_report - killed_at:.3f} s")
                    self.assertLess(coupler_report - killed_at, REPORT_DEADLINE_S)
                self.assert_nothing_left(run)
                summary = read_summary(run.out)
                self.assertEqual((summary["status"], summary["exit_code"]), ("participant_lost", 4))
                self.assertEqual(summary["lost_participant"], victim)
                history = read_rows(run.out / "history.csv")
                self.assertGreaterEqual(len(history), accepted)
                self.assertEqual([r["step"] for r in history[:accepted]],
                                 [r["step"] for r in run.history_rows("coupling")[:accepted]])
                self.assertTrue(all(r["disp_last_y"] is not None for r in history[:accepted]))

    def test_frozen_participant_is_found_by_heartbeat_and_reported_within_5_s(self):
        # SIGSTOP keeps the TCP connection open: only the missing heartbeats reveal the loss.
        run = LauncherRun(self, "freeze", scene(name="freeze", time={"end": 100.0}, structure={"solve_delay": 0.005}))
        self.assertTrue(wait_for(lambda: len(run.history_rows("coupling")) >= 3, 30.0), run.stderr())
        pid = run.pid_of("mock_structure")
        frozen_at = time.monotonic()
        os.kill(pid, signal.SIGSTOP)
        self.assertEqual(run.wait(), 4, run.stderr())
        reported = run.first_line_after(frozen_at, "[coupler]", "mock_structure", "lost")
        self.assertIsNotNone(reported, run.stderr())
        print(f"\nmock_structure frozen: the coupler reported it lost after {reported - frozen_at:.2f} s, every "
              f"process gone after {time.monotonic() - frozen_at:.2f} s")
        self.assertLess(reported - frozen_at, REPORT_DEADLINE_S)
        self.assert_nothing_left(run)
        summary = read_summary(run.out)
        self.assertEqual((summary["status"], summary["lost_participant"]), ("participant_lost", "mock_structure"))

    def test_crashing_participant_is_lost_with_exit_4(self):
        run = LauncherRun(self, "crash", scene(name="crash", structure={"fault": {"step": 3, "mode": "crash"}}))
        self.assertEqual(run.wait(), 4, run.stderr())
        self.assert_nothing_left(run)
        summary = read_summary(run.out)
        self.assertEqual(summary["lost_participant"], "mock_structure")
        self.assertIn("SIGABRT", summary["message"])
        self.assertGreaterEqual(summary["steps"], 1)

    def test_participant_crashing_while_requests_are_queued_is_lost_with_exit_4(self):
        # The participant aborts while handling the ACCEPT of step 4: the coupler has already queued the next
        # BEGIN_STEP to both and the fluid's first SOLVE of step 5 behind it (docs/protocol.md §5). The loss is
        # named, nothing is left, and the run keeps exactly the steps both participants accepted (1-3: step 4 is
        # recorded only once both ACCEPTs are confirmed).
        for victim, section in (("mock_structure", "structure"), ("mock_fluid", "fluid")):
            with self.subTest(victim=victim):
                content = scene(name=f"queued_{victim}", **{section: {"fault": {"step": 4, "mode": "crash",
                                                                                "at": "accept"}}})
                run = LauncherRun(self, f"queued_{victim}", content)
                started = time.monotonic()
                self.assertEqual(run.wait(), 4, run.stderr())
                print(f"\n{victim} crashed on a queued ACCEPT: every process gone after "
                      f"{time.monotonic() - started:.2f} s from the start")
                self.assert_nothing_left(run)
                summary = read_summary(run.out)
                self.assertEqual((summary["status"], summary["lost_participant"]), ("participant_lost", victim))
                self.assertIn("SIGABRT", summary["message"])
                self.assertEqual([r["step"] for r in run.history_rows("coupling")], [1, 2, 3])

    def test_interrupting_the_launcher_stops_every_process(self):
        for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
            with self.subTest(signal=sig.name):
                content = scene(name=f"interrupt_{sig.name}", structure={"fault": {"step": 3, "mode": "hang"}})
                run = LauncherRun(self, f"interrupt_{sig.name}", content)
                hanging = lambda: "hanging" in (run.out / "logs" / "mock_structure.log").read_text() \
                    if (run.out / "logs" / "mock_structure.log").is_file() else False
                self.assertTrue(wait_for(hanging, 30.0), run.stderr())
                sent_at = time.monotonic()
                run.process.send_signal(sig)
                self.assertEqual(run.wait(), code, run.stderr())
                print(f"\n{sig.name}: every process gone after {time.monotonic() - sent_at:.2f} s")
                self.assert_nothing_left(run)
                summary = read_summary(run.out)
                self.assertEqual(summary["status"], "interrupted")
                self.assertGreaterEqual(len(read_rows(run.out / "history.csv")), 1)

    def test_failed_solve_cuts_dt_and_the_run_recovers_the_exact_answer(self):
        content = scene(name="dt_cut", fluid={"fault": {"step": 3, "mode": "not_converged", "count": 2}})
        folder = fresh_dir("failures/dt_cut")
        result = run_launcher(write_scene(content, folder), folder / "out")
        self.assertEqual(result.returncode, 0, result.stderr)
        summary = read_summary(folder / "out")
        self.assertGreaterEqual(summary["coupling"]["rejected_steps"], 2)
        rows = read_rows(folder / "out" / "history.csv")
        dts = [row["dt"] for row in rows]
        self.assertLessEqual(min(dts), 0.01 / 4 * (1 + 1e-9))
        self.assertAlmostEqual(rows[-1]["time"], 0.2, delta=1e-12)
        exact = monolithic_displacements(content, dts, content["fluid"]["interface_nodes"] - 1)
        self.assertAlmostEqual(rows[-1]["disp_last_y"], exact[-1], delta=1e-7 * abs(exact[-1]))

    def test_persistent_failure_is_a_numerical_failure_with_exit_3(self):
        content = scene(name="dt_min", fluid={"fault": {"step": 3, "mode": "not_converged", "count": 1000}})
        folder = fresh_dir("failures/dt_min")
        result = run_launcher(write_scene(content, folder), folder / "out")
        self.assertEqual(result.returncode, 3, result.stderr)
        summary = read_summary(folder / "out")
        self.assertEqual(summary["status"], "numerical_failure")
        self.assertGreaterEqual(len(read_rows(folder / "out" / "history.csv")), 1)
        self.assertEqual(pids_mentioning(str(folder / "out")), {})


if __name__ == "__main__":
    unittest.main()
