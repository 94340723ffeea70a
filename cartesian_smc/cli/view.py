"""``cartesian-smc view``: a saved result played live in meshcat, or written as HTML."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from ..view.result_view import MAX_FPS
from .interrupt import Interrupted

__all__ = ["add_parser", "run"]


def _fps(text: str) -> float:
    """Frames per simulated second: 0 < fps ≤ :data:`~cartesian_smc.view.result_view.MAX_FPS`."""

    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 < value <= MAX_FPS:  # NaN too
        raise argparse.ArgumentTypeError(
            f"expected frames per simulated second in (0, {MAX_FPS:g}], got {text!r}"
        )
    return value


def add_parser(subparsers) -> None:
    """Register ``view`` on ``subparsers``."""
    view = subparsers.add_parser(
        "view",
        help="play a saved result in meshcat, or write it as a standalone HTML animation",
        description="Show RESULT.npz on its robot: the arm, the desired path, the "
        "end-effector trace and the desired point.  With --html, write a "
        "self-contained animation (open FILE#t=1.5 to see t = 1.5 s).  "
        "Otherwise play it live: on the server at --zmq-url, or on a new "
        "server whose URL is printed (playback starts when a browser connects).",
    )
    view.add_argument("result", type=Path, metavar="RESULT.npz")
    view.add_argument("--html", type=Path, metavar="FILE", help="write an HTML animation")
    view.add_argument("--zmq-url", help="ZMQ URL of a running meshcat server")
    view.add_argument("--speed", type=float, default=1.0, help="× real time (default 1)")
    view.add_argument("--fps", type=_fps, default=30.0,
                      help=f"frames per simulated second (default 30, at most {MAX_FPS:g})")
    view.add_argument("--ghost", type=Path, metavar="OTHER.npz", help="a second result, ghosted")
    view.add_argument(
        "--urdf", type=Path, help="robot URDF (default: the robot the result records); drawn "
        "with the task the result records unless --frame, --offset or --task say otherwise"
    )
    view.add_argument("--frame", help="task frame of --urdf (default: the result's, e.g. ee "
                      "for the paper's arm; a frame --urdf lacks is refused, listing its links)")
    view.add_argument("--offset", type=float, nargs=3, metavar=("X", "Y", "Z"),
                      help="task point in --frame, m (default: the result's)")
    view.add_argument("--task", choices=["position", "pose", "planar_pose"],
                      help="task of --urdf (default: the result's)")
    view.add_argument("--lock", nargs="+", metavar="JOINT[=VALUE]",
                      help="joints of --urdf held fixed, as the run locked them (rad, m; "
                           "default: their neutral position)")
    view.add_argument(
        "--keep-open",
        action="store_true",
        help="keep the server started for live play running after playback",
    )
    view.set_defaults(handler=run)


def _robot(args, result):
    """The robot to draw: --urdf (with --frame, --offset, --task, --lock) or the result's own.

    On --urdf, the task frame, the offset and the task not given are those the
    result's run had (:func:`_recorded_task`).
    """
    from ..model.robots import load_robot
    from ..view.drawable import robot_of

    if args.urdf is None:
        if args.lock is not None:
            raise ValueError(
                f"--lock {' '.join(args.lock)} needs --urdf: the result's own robot is drawn "
                "with the locks it records"
            )
        return robot_of(result)
    recorded = _recorded_task(result)
    frame = args.frame or recorded["frame"]
    whence = f"--frame {frame}" if args.frame else "the frame of the result's run"
    _check_frame(args.urdf, frame, whence)
    return load_robot(
        str(args.urdf), frame=frame, offset=args.offset or recorded["offset"],
        task=args.task or recorded["task"], gravity="none", lock=args.lock,
    )


def _recorded_task(result) -> dict:
    """The task frame, offset and task of the run of ``result``, as its scenario records them
    (a setting it leaves to the robot: that robot's default; no scenario: the paper's arm's)."""
    from ..model.robots import KNOWN_ROBOTS

    s = (result.scenario if result is not None else None) or {}
    known = KNOWN_ROBOTS.get(s.get("robot") or "paper")
    return {key: s.get(key) or (getattr(known, key) if known else None)
            for key in ("frame", "offset", "task")}


def _check_frame(urdf: Path, frame, whence: str) -> None:
    """Refuse a task frame ``urdf`` lacks, naming where it came from and the URDF's links."""
    import pinocchio as pin

    from ..errors import ModelError
    from ..model.loading import urdf_model

    model = urdf_model(urdf)[1]
    if frame is not None and not model.existFrame(frame):
        links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        raise ModelError(
            f"--urdf {str(urdf)!r} has no frame {frame!r} ({whence}): its links are "
            f"{', '.join(links)}; give one as --frame"
        )


def _view(args) -> int:
    from ..io.result import Result
    from ..view.result_view import ResultView, check_speed, connect

    if args.html is None:
        check_speed(args.speed)  # before a server is started
    result = Result.load(args.result)
    ghost = Result.load(args.ghost) if args.ghost else None
    for label, shown in (("result", result), ("ghost", ghost)):
        if shown is not None and shown.status != "complete":
            print(
                f"note: the {label} is a partial run (status {shown.status!r}, "
                f"{len(shown.t)} samples): {shown.message}",
                file=sys.stderr,
            )
    view = ResultView(result, _robot(args, result), ghost=ghost, fps=args.fps)
    files = ", ".join(str(f) for f in view.files) or "none (primitives only)"
    print(f"robot {view.robot.name!r} from {view.robot.source}; its mesh files, "
          f"{'embedded' if args.html is not None else 'drawn'}: {files}", flush=True)
    if args.html is not None:
        start = time.perf_counter()
        path = view.write_html(args.html)
        size = path.stat().st_size / 1e6
        print(f"wrote {path} ({size:.1f} MB in {time.perf_counter() - start:.1f} s)")
        return 0
    vis = connect(args.zmq_url)
    print(f"meshcat viewer: {vis.url()}", flush=True)
    if args.zmq_url is None:
        print("waiting for a browser to open that URL ...", flush=True)
        vis.wait()
    view.play(vis, speed=args.speed)
    if args.zmq_url is None and args.keep_open:
        print("played; the scene stays open until Ctrl-C", flush=True)
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0


def run(args) -> int:
    """``view``; on Ctrl-C or SIGTERM the meshcat server it started is stopped on exit."""
    try:
        return _view(args)
    except KeyboardInterrupt:
        raise Interrupted("playback stopped; nothing was written") from None

