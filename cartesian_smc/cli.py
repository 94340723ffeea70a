"""Command-line interface: ``cartesian-smc``."""

from __future__ import annotations

import argparse
import sys


def _describe(args) -> int:
    from .assets import paper_arm

    arm = paper_arm(gravity=args.gravity)
    print(arm)
    print(f"  URDF: {arm.source}")
    print(f"  theta ({arm.n_parameters} parameters): {arm.theta.round(4).tolist()}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cartesian-smc",
        description="Cartesian tracking controllers for manipulators with uncertain models.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    describe = sub.add_parser("describe", help="print the paper's arm as loaded from its URDF")
    describe.add_argument(
        "--gravity",
        choices=["in_plane", "normal"],
        default="in_plane",
        help="gravity in the plane of motion (default) or normal to it",
    )
    describe.set_defaults(func=_describe)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
