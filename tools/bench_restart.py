#!/usr/bin/python3
"""What checkpoints cost (docs/restart.md, docs/performance.md "Restart"): each scene run through the launcher
without checkpoints and with `--checkpoint-every N` for each N, in one session, side by side.

Usage: bench_restart.py [--scenes A.json,B.json] [--every 100,10,1] [--rounds 3] [--bin-dir DIR] [--out DIR]

Prints one row per scene and N: accepted steps, checkpoints written, the driver's wall time (its summary's
wall_time_s, the median of --rounds runs), the time per checkpoint ((wall_N - wall_0) / checkpoints), the size
of one checkpoint (all its files) and the run's overhead against the run without checkpoints. A checkpoint is
written with fsync (docs/restart.md "Guarantees"), so its time depends on the disk. Exit 0, 1 if a run failed.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SCENES = ["cases/bird_rigid_plate_coarse.json", "cases/light_gate.json"]


def run(scene: Path, out: Path, bin_dir: Path, every: int) -> dict:
    command = ["/usr/bin/python3", str(ROOT / "tools" / "launcher.py"), str(scene), "--out", str(out), "--no-plots",
               "--bin-dir", str(bin_dir)]
    if every:
        command += ["--checkpoint-every", str(every)]
    done = subprocess.run(command, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if done.returncode != 0:
        sys.stderr.write(done.stderr)
        raise SystemExit(f"bench_restart: {scene.name} with --checkpoint-every {every} failed ({done.returncode})")
    summary = json.loads((out / "summary.json").read_text())
    driver = next((json.loads(p.read_text()) for p in (out / "summary_coupling.json", out / "summary_fluid.json",
                                                        out / "summary_solid.json") if p.exists()), {})
    folders = sorted((out / "checkpoints").glob("step-*")) if every else []
    size = sum(f.stat().st_size for f in folders[-1].iterdir()) if folders else 0
    return {"steps": summary["steps"], "wall": driver.get("wall_time_s", summary["wall_time_s"]), "size": size}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default=",".join(DEFAULT_SCENES))
    parser.add_argument("--every", default="100,10,1")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--bin-dir", default=os.environ.get("PFSI_BIN_DIR") or str(ROOT / "build" / "bin"))
    parser.add_argument("--out", default="/tmp/pfsi_bench_restart")
    args = parser.parse_args()
    bin_dir = Path(args.bin_dir).resolve()
    print("| scene | N | steps | checkpoints | wall, s | per checkpoint, ms | checkpoint size, kB | overhead |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for scene_text in args.scenes.split(","):
        scene = (ROOT / scene_text).resolve() if not Path(scene_text).is_absolute() else Path(scene_text)
        base = None
        for every in [0] + [int(n) for n in args.every.split(",")]:
            rows = [run(scene, Path(args.out) / f"{scene.stem}_{every}_{r}", bin_dir, every) for r in range(args.rounds)]
            wall = statistics.median(r["wall"] for r in rows)
            steps = rows[0]["steps"]
            if every == 0:
                base = wall
                print(f"| {scene.stem} | none | {steps} | 0 | {wall:.2f} | - | - | - |")
                continue
            count = (steps - 1) // every   # none after the last step
            per = 1e3 * (wall - base) / count if count else float("nan")
            print(f"| {scene.stem} | {every} | {steps} | {count} | {wall:.2f} | {per:.1f} | "
                  f"{rows[0]['size'] / 1e3:.0f} | {100 * (wall - base) / base:+.0f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
