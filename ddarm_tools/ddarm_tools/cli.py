"""``ddarm_tools``: command-line tools of ddarm, one subcommand each.

    ddarm_tools recover BAG [--out DIR]
    ddarm_tools experiment NAME [--short] [--out DIR]

Each subcommand module provides ``add_parser(subparsers)``, which sets ``func(args) -> exit code``.
Bad input exits with status 2 and one line naming what is wrong.
"""
from __future__ import annotations

import argparse
import sys

from .bag import BagError, recover_cmd
from .experiments import cli as experiment_cmd

COMMANDS = (recover_cmd, experiment_cmd)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] in experiment_cmd.PASSTHROUGH:
        return experiment_cmd.PASSTHROUGH[argv[0]](argv[1:])
    parser = argparse.ArgumentParser(prog="ddarm_tools", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(sub)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except BagError as err:
        print(f"ddarm_tools {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
