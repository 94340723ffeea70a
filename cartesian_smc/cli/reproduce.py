"""``cartesian-smc reproduce``: the paper's experiments, their studies, figures and report."""

from __future__ import annotations

import sys
import time

from .args import folder, workers
from .interrupt import Interrupted

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> None:
    """Register ``reproduce`` on ``subparsers``."""
    rep = subparsers.add_parser(
        "reproduce",
        help="run the paper's experiments; write figures, data, summary.json and report.md",
        description="Run the paper's three experiments (Table 2 gains) and "
        "the tuned variants under both readings of gravity, and the studies the "
        "report rests on; write the recorded results (.npz), the figures of "
        "Figs. 2-5 (.png), the animations (.html), summary.json and report.md "
        "into DIR.",
    )
    rep.add_argument("--out", type=folder, required=True, metavar="DIR", help="output folder")
    rep.add_argument(
        "--ambiguities",
        action="store_true",
        help="also rerun under the paper's other open readings: circle speed, sign of the "
        "error, gain after t_b, sign function (50 runs more, and those that chatter again "
        "at dt/2)",
    )
    rep.add_argument(
        "--no-animations",
        action="store_true",
        help="skip the standalone HTML animations (one per run, about 1 MB each)",
    )
    rep.add_argument(
        "--no-robustness",
        action="store_true",
        help="skip the studies (Γ, γ_p at dt and dt/2, seeded and uniform parameter errors: "
        "150 runs; K_d × γ_p at dt and dt/2: 48 runs) and the benchmark of the controllers "
        "against the baselines (its report protocol: 65 runs)",
    )
    rep.add_argument("--workers", type=workers, default=2, help="processes (default 2)")
    rep.set_defaults(handler=run)


def run(args) -> int:
    """``reproduce``: the paper's experiments, figures, studies and report in --out."""
    from ..study.reproduce import reproduce

    start = time.perf_counter()
    try:
        reproduce(
            args.out,
            ambiguities=args.ambiguities,
            animations=not args.no_animations,
            robustness=not args.no_robustness,
            workers=args.workers,
            log=lambda line: print(line, file=sys.stderr, flush=True),
            progress=sys.stderr.isatty(),
        )
    except KeyboardInterrupt:
        raise Interrupted(
            f"the files written so far are in {args.out}; rerun the same command to finish "
            "(the robustness sweep resumes where it stopped)"
        ) from None
    print(f"done in {time.perf_counter() - start:.1f} s; open {args.out}/report.md")
    return 0

