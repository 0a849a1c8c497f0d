"""Starting the processes, watching them, stopping them all on a failure or an interrupt, progress lines."""

from __future__ import annotations

import argparse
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
from pathlib import Path
from typing import Any

from pfsi_launcher.base import (ERROR_LINE, EXIT_BAD_INPUT, EXIT_LOST, EXIT_NUMERICAL, EXIT_OK, EXIT_START_FAILED,
    GRACE_AFTER_FAILURE_S, GRACE_AFTER_SUCCESS_S, GRACE_AFTER_TERM_S, GRACE_WITHOUT_COUPLER_S, LOST_REPORT, ROOT,
    write_json)
from pfsi_launcher.plan import Process, child_setup, signal_name
from pfsi_launcher.restart import CHECKPOINT_FOLDER
from pfsi_launcher.run_folder import make_socket_dir, write_secret


def free_port(address: str = "127.0.0.1") -> int:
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




def duration(seconds: float) -> str:
    """'42 s', '3 min 20 s', '2 h 05 min'."""
    seconds = int(round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


class Progress:
    """PROGRESS lines -> one refreshing line on a tty, periodic lines otherwise."""

    def __init__(self, t_end: float, interval: float) -> None:
        self.t_end = t_end
        self.fields = None
        self.start = time.monotonic()
        self.tty = sys.stderr.isatty()
        self.interval = 0.2 if self.tty else interval
        self.last_shown = self.start
        self.lock = threading.Lock()
        self.line_open = False

    def update(self, fields: dict[str, Any]) -> None:
        with self.lock:
            self.fields = fields

    def text(self) -> str:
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

    def tick(self, force: bool = False) -> None:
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

    def message(self, text: str) -> None:
        """Print a line without breaking the refreshing progress line."""
        with self.lock:
            if self.line_open:
                sys.stderr.write("\r\033[K")
                self.line_open = False
            sys.stderr.write(text + "\n")
            sys.stderr.flush()

    def close(self) -> None:
        with self.lock:
            if self.line_open:
                sys.stderr.write("\n")
                self.line_open = False


def pump(process: Process, stream: Any, is_stdout: bool, progress: Any, progress_source: bool,
         lost_reports: list[str]) -> None:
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


def signal_group(process: Process, sig: int) -> None:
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
