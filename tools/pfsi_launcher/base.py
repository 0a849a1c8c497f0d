"""What every part of the launcher shares: the repository root, the exit codes and their status names, the
user-error exception, JSON files written atomically."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any, NoReturn

from pfsi_launcher.scene_text import load_json_text


ROOT = Path(__file__).resolve().parent.parent.parent   # the repository (tools/pfsi_launcher/base.py)
DEFAULT_SCENE = ROOT / "cases" / "bird_rigid_plate_coarse.json"

# The one table of exit codes and status names, shared with C++ (common/exit_codes.json; CMake generates
# common/ExitCodes.hpp from it). The launcher names its own failure (code 1) launcher_error.
EXIT_CODES = {entry["enum"]: entry for entry in json.loads((ROOT / "common" / "exit_codes.json").read_text())["codes"]}
EXIT_OK, EXIT_LAUNCHER_ERROR, EXIT_BAD_INPUT, EXIT_NUMERICAL, EXIT_LOST = (
    EXIT_CODES[name]["code"] for name in ("Ok", "Failure", "BadInput", "NumericalFailure", "ParticipantLost"))
EXIT_OF_STATUS = {**{entry["status"]: entry["code"] for entry in EXIT_CODES.values()}, "launcher_error": 1}
STATUS_OF_EXIT = {**{entry["code"]: entry["status"] for entry in EXIT_CODES.values()},
                  EXIT_LAUNCHER_ERROR: "launcher_error"}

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


def bad(field: str, message: str) -> NoReturn:
    raise BadInput(f"{field}: {message}")


def read_json(path: Path) -> dict[str, Any] | None:
    """A JSON object another program wrote; None when missing, unreadable, too deep or not an object."""
    try:
        value = load_json_text(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError):
        return None
    return value if isinstance(value, dict) else None


def write_json(path: Path, value: Any) -> None:
    tmp = path.with_suffix(".json.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(value, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)
