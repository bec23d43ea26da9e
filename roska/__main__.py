"""``python -m roska``: the version, and where each command lives.

``python -m roska --version`` prints the version; without arguments it lists the commands (each
also a console script of the installed package).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from roska import __version__

#: console script -> (module, what it does)
COMMANDS: dict[str, tuple[str, str]] = {
    "roska-train": ("roska.main", "train a method on a task (Hydra: task=ant method=roska ...)"),
    "roska-report": ("roska.report", "tables and figures of finished runs"),
    "roska-play": ("roska.play", "evaluate or record a run's policy"),
    "roska-export": ("roska.export", "export a run's policy (TorchScript, ONNX)"),
    "roska-reward": ("roska.reward", "check a reward file: static checks, compile, dry run"),
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="roska",
        description="roska: reward-policy co-evolution. Commands (each also python -m MODULE):\n"
        + "\n".join(f"  {name:<13} {mod:<13} {what}" for name, (mod, what) in COMMANDS.items()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"roska {__version__}")
    parser.parse_args(argv)
    parser.print_help()
    return 0


if __name__ == "__main__":
    sys.exit(main())
