"""The ``eild-lmp`` command line.

Exit status: 0 on success, 2 for bad input (nothing is written or changed),
1 when a simulation fails (partial outputs are kept and marked failed).
"""

from __future__ import annotations

import argparse
import sys

from . import __version__
from .errors import EildError, InputError, RunFailedError


def _cmd_run(args) -> int:
    from . import lammps_runtime as rt
    from .runner import format_summary, run_scene
    from .scene import load_scene

    scene = load_scene(args.scene)
    summary = run_scene(scene, args.out, force=args.force, progress=not args.no_progress)
    if rt.rank() == 0:
        print(format_summary(summary))
        print(f"  run directory {args.out}")
    return 0


def _cmd_deck(args) -> int:
    from .runner import write_deck_dir
    from .scene import load_scene

    scene = load_scene(args.scene)
    rd = write_deck_dir(scene, args.out, force=args.force)
    print(f"deck written to {rd.deck}; run it with:  cd {rd.path} && lmp -in deck/in.eild")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="eild-lmp",
        description="Heterogeneous bonded-particle fracture tests on LAMMPS with simulated acoustic emission.",
    )
    p.add_argument("--version", action="version", version=f"eild-lmp {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    r = sub.add_parser("run", help="build the specimen, write the deck and run it")
    r.add_argument("scene", help="scene file (TOML)")
    r.add_argument("--out", required=True, help="run directory to create")
    r.add_argument("--force", action="store_true", help="replace an existing run directory")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_run)

    d = sub.add_parser("deck", help="write the LAMMPS deck only")
    d.add_argument("scene", help="scene file (TOML)")
    d.add_argument("--out", required=True, help="deck directory to create")
    d.add_argument("--force", action="store_true", help="replace an existing deck directory")
    d.set_defaults(func=_cmd_deck)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except InputError as err:
        print(f"eild-lmp: error: {err}", file=sys.stderr)
        return 2
    except RunFailedError as err:
        print(f"eild-lmp: run failed: {err}", file=sys.stderr)
        return 1
    except EildError as err:
        print(f"eild-lmp: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("eild-lmp: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
