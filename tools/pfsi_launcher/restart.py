"""Restart of a run (docs/restart.md): what `./run_case --checkpoint-every N` records so that
`./run_case --restart DIR` can continue the run in DIR from its newest complete checkpoint."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

CHECKPOINT_FOLDER = "checkpoints"   # OUT/checkpoints/step-NNNNNNNNN/{<process>.ckp, COMPLETE}
RUN_FILE = "run.json"               # OUT/checkpoints/run.json: the scene and the options of the first run


class RestartError(Exception):
    """--restart DIR cannot continue: the message names DIR and what is missing."""


def write_restart_info(out_dir: Path, scene_file: Path, args: Any) -> None:
    """OUT/checkpoints/run.json: the scene file and the launcher options the continuation must reuse."""
    folder = out_dir / CHECKPOINT_FOLDER
    folder.mkdir(parents=True, exist_ok=True)
    info = {"scene_file": str(scene_file), "checkpoint_every": args.checkpoint_every,
            "transport": args.transport, "bind_address": args.bind_address, "force": bool(args.force)}
    tmp = folder / (RUN_FILE + ".tmp")
    tmp.write_text(json.dumps(info, indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, folder / RUN_FILE)


def complete_checkpoints(folder: Path) -> list[tuple[int, Path]]:
    """The complete checkpoints under `folder` (a COMPLETE marker), oldest first: (step, path)."""
    found = []
    for path in folder.glob("step-*"):
        suffix = path.name[len("step-"):]
        if suffix.isdigit() and (path / "COMPLETE").is_file():
            found.append((int(suffix), path))
    return sorted(found)


def read_restart_info(out_dir: Path) -> dict[str, Any]:
    """What `--restart DIR` continues: run.json plus the newest complete checkpoint ("checkpoint", "step")."""
    folder = out_dir / CHECKPOINT_FOLDER
    try:
        info = json.loads((folder / RUN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise RestartError(f"--restart {out_dir}: {folder / RUN_FILE} is missing or unreadable ({error}): "
                           "DIR must be the output folder of a run started with --checkpoint-every N") from None
    if not isinstance(info, dict) or not isinstance(info.get("scene_file"), str):
        raise RestartError(f"--restart {out_dir}: {folder / RUN_FILE} does not name the run's scene_file")
    checkpoints = complete_checkpoints(folder)
    if not checkpoints:
        raise RestartError(f"--restart {out_dir}: no complete checkpoint in {folder} (the run stopped before "
                           "its first one: start it again)")
    info["step"], checkpoint = checkpoints[-1]
    info["checkpoint"] = str(checkpoint)
    return info
