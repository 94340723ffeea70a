"""The meshcat view: scene on a real server, standalone HTML, and what a browser shows."""

import base64
import dataclasses
import os
import re
import shutil
import signal
import subprocess
import threading
import time

import numpy as np
import pytest
import umsgpack
from conftest import free_port, meshcat_server_process

from cartesian_smc import ModelError, Robot
from cartesian_smc.cli import main
from cartesian_smc.errors import RobotMismatchError, ViewerConnectionError
from cartesian_smc.model.assets import urdf_path
from cartesian_smc.study import Scenario, paper_experiments, run
from cartesian_smc.view.result_view import ROOT, ResultView, SceneRecorder, connect

#: Arm link colours of the URDF (RGB 0-255): link1 blue, link2 orange.
BLUE = np.array([31, 120, 181])
ORANGE = np.array([255, 128, 13])


@pytest.fixture(scope="module")
def short_runs():
    """Case 2 and Case 1 over half a revolution (1.5 s): the arm ends far from where it began."""
    experiments = paper_experiments()
    return {c: run(experiments[c].replace(duration=1.5)) for c in ("case1", "case2")}


def scene_commands(html: str) -> list[dict]:
    """The meshcat commands embedded (base64 msgpack) in a page, decoded."""
    blobs = re.findall(r'(?:decode\("|base64,)([A-Za-z0-9+/=]+)"', html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def paths_of(commands, kind):
    return {c["path"] for c in commands if c["type"] == kind}


# ------------------------------------------------------------------ live server
def test_live_play_puts_arm_path_trace_and_target_in_the_server_scene(meshcat_server, short_runs):
    vis = connect(meshcat_server)
    view = ResultView(short_runs["case2"], ghost=short_runs["case1"])
    now, sleeps = [0.0], []

    def sleep(seconds):  # a simulated clock: sleeping is the only thing that takes time
        sleeps.append(seconds)
        now[0] += seconds

    view.play(vis, speed=2.0, clock=lambda: now[0], sleep=sleep)
    objects = paths_of(scene_commands(vis.static_html()), "set_object")
    for name in ("arm/visuals/link1_0", "arm/visuals/link2_0", "path", "trace", "target"):
        assert f"/meshcat/{ROOT}/{name}" in objects, name
    assert f"/meshcat/{ROOT}/ghost/visuals/link1_0" in objects
    # 1.5 s of motion at twice real time: the last frame is shown at 0.75 s
    assert now[0] == pytest.approx(0.75) and len(sleeps) == 45


def test_unreachable_server_is_named_within_seconds():
    url = f"tcp://127.0.0.1:{free_port()}"
    start = time.perf_counter()
    with pytest.raises(ViewerConnectionError, match=re.escape(url)):
        connect(url, timeout=1.0)
    assert time.perf_counter() - start < 5.0


def test_malformed_zmq_url_is_refused():
    with pytest.raises(ViewerConnectionError, match="not-a-url"):
        connect("not-a-url", timeout=1.0)


def test_a_server_that_stops_answering_is_given_up_on_with_its_url(short_runs, monkeypatch):
    from cartesian_smc.view import viewer_window

    monkeypatch.setattr(viewer_window, "ANSWER_TIMEOUT", 0.5)
    with meshcat_server_process() as (url, server):
        vis = connect(url)
        server.send_signal(signal.SIGSTOP)  # alive, but no longer answering
        raised = []

        def draw():
            try:
                ResultView(short_runs["case2"]).draw(vis)
            except ViewerConnectionError as exc:
                raised.append(exc)

        drawing = threading.Thread(target=draw, daemon=True)  # bounded even if it never ends
        drawing.start()
        drawing.join(30)
        server.send_signal(signal.SIGCONT)
        assert not drawing.is_alive() and len(raised) == 1
        assert re.search(f"{url}.* has not answered for", str(raised[0]))


def test_view_cli_plays_on_an_existing_server(meshcat_server, short_runs, tmp_path, capsys):
    path = short_runs["case1"].save(tmp_path / "case1.npz")
    assert main(["view", str(path), "--zmq-url", meshcat_server, "--speed", "50"]) == 0
    assert "http://127.0.0.1:" in capsys.readouterr().out


# --------------------------------------------------------------------- the HTML
def test_html_holds_the_scene_and_an_animation_on_the_time_axis(short_runs):
    result = short_runs["case2"]
    view = ResultView(result, fps=30)
    commands = scene_commands(view.html())
    objects = paths_of(commands, "set_object")
    assert {f"/meshcat/{ROOT}/path", f"/meshcat/{ROOT}/target"} <= objects
    segments = [p for p in objects if p.startswith(f"/meshcat/{ROOT}/trace/")]
    frames = len(view.frame_times())
    assert frames == 46 and len(segments) == frames - 1  # 0, 1/30, ..., 1.5 s
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    link = clips[f"/meshcat/{ROOT}/arm/visuals/link2_0"]
    assert link["fps"] == 30
    times = [k["time"] for k in link["tracks"][0]["keys"]]
    assert times == list(range(frames))  # frame k is t = k / 30 s
    # the target follows x_d: its last key is x_d(1.5 s) (plane z = 0 of the arm)
    target = clips[f"/meshcat/{ROOT}/target"]["tracks"][0]["keys"]
    np.testing.assert_allclose(target[-1]["value"], [*result.x_d[-1], 0.0], atol=1e-9)


def test_inline_view_for_jupyter_embeds_the_page(short_runs):
    cell = ResultView(short_runs["case1"]).inline(height=300)
    assert cell.data.startswith("<div><iframe srcdoc=") and "height: 300px" in cell.data
    assert "MeshCat.Viewer" in cell.data


def test_html_is_self_contained(short_runs, tmp_path):
    html = ResultView(short_runs["case1"]).html()
    assert "<script src" not in html and "<link" not in html
    assert "fetch(" not in html.split("var viewer", 1)[1]  # scene commands decode in place
    path = ResultView(short_runs["case1"]).write_html(tmp_path / "a.html")
    assert path.stat().st_size > 800_000  # the viewer itself travels in the file


def test_result_of_another_robot_is_refused(short_runs):
    other = dataclasses.replace(short_runs["case1"], robot_fingerprint="0123456789abcdef")
    with pytest.raises(RobotMismatchError, match="0123456789abcdef"):
        ResultView(other)
    with pytest.raises(RobotMismatchError, match="ghost"):
        ResultView(short_runs["case1"], ghost=other)
    pendulum = Robot.from_example_robot_data("double_pendulum", "link2", offset=[0, 0, 0.2])
    with pytest.raises(RobotMismatchError, match="double_pendulum"):
        ResultView(short_runs["case1"], pendulum)


@pytest.mark.parametrize("fps", [0.0, -30.0, float("nan")])
def test_bad_fps_refused(short_runs, fps):
    with pytest.raises(ValueError, match="fps"):
        ResultView(short_runs["case1"], fps=fps)


@pytest.mark.parametrize("speed", ["0", "-1", "nan", "inf"])
def test_a_bad_speed_is_refused_before_a_meshcat_server_starts(short_runs, speed, tmp_path,
                                                               capsys):
    # with no --zmq-url, a server would start and wait for a browser: the check comes first
    path = short_runs["case2"].save(tmp_path / "case2.npz")
    assert main(["view", str(path), f"--speed={speed}"]) == 2
    assert "speed must be a positive multiple of real time" in capsys.readouterr().err


def test_bad_speed_refused(short_runs):
    view = ResultView(short_runs["case1"])
    with pytest.raises(ValueError, match="speed"):
        view.play(None, speed=0.0)


def test_robot_without_urdf_has_no_visuals(arm):
    bare = Robot(arm.model, "ee")
    with pytest.raises(ModelError, match="no URDF"):
        bare.visual_model()


def test_view_cli_writes_html_and_names_bad_files(short_runs, tmp_path, capsys):
    path = short_runs["case2"].save(tmp_path / "case2.npz")
    out = tmp_path / "case2.html"
    assert main(["view", str(path), "--html", str(out)]) == 0
    assert out.stat().st_size > 800_000 and "MB" in capsys.readouterr().out
    assert main(["view", str(tmp_path / "missing.npz"), "--html", str(out)]) == 2
    assert "missing.npz" in capsys.readouterr().err
    (tmp_path / "corrupt.npz").write_bytes(b"not a zip file")
    assert main(["view", str(tmp_path / "corrupt.npz"), "--html", str(out)]) == 2
    assert "corrupt.npz" in capsys.readouterr().err


def test_view_on_a_urdf_takes_the_task_the_result_records(tmp_path, capsys):
    """`view --urdf FILE` without --frame or --task draws FILE with the run's frame and task."""
    urdf = str(urdf_path("planar_3r.urdf"))
    own = run(Scenario(controller="case2", robot=urdf, frame="tool", task="planar_pose",
                       duration=0.2))
    path = own.save(tmp_path / "own.npz")
    assert main(["view", str(path), "--urdf", urdf, "--html", str(tmp_path / "own.html")]) == 0
    assert "wrote" in capsys.readouterr().out


def test_view_on_a_urdf_without_the_results_frame_lists_its_links(short_runs, tmp_path, capsys):
    path = short_runs["case2"].save(tmp_path / "case2.npz")  # the paper's arm: frame ee
    urdf = str(urdf_path("planar_3r.urdf"))
    links = "its links are base_link, link1, link2, link3, tool; give one as --frame"
    for extra, whence in (([], "the frame of the result's run"), (["--frame", "ee"], "--frame ee")):
        code = main(["view", str(path), "--urdf", urdf, *extra, "--html", str(tmp_path / "a")])
        assert code == 2
        assert capsys.readouterr().err.splitlines() == [
            f"cartesian-smc: error: --urdf {urdf!r} has no frame 'ee' ({whence}): {links}"]
    assert not (tmp_path / "a").exists()


def test_scene_recorder_keeps_what_the_server_keeps():
    import meshcat
    import meshcat.geometry as mg

    vis = meshcat.Visualizer(window=SceneRecorder())
    vis["a/b"].set_object(mg.Sphere(0.1))
    vis["a/c"].set_object(mg.Box([1, 1, 1]))
    vis["a/b"].set_transform(np.eye(4))
    vis["a/c"].delete()
    commands = [umsgpack.unpackb(c) for c in vis.window.commands()]
    assert [(c["type"], c["path"]) for c in commands] == [
        ("set_object", "/meshcat/a/b"),
        ("set_transform", "/meshcat/a/b"),
    ]


# ---------------------------------------------------------------- the browser
def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    if os.environ.get("CI"):
        pytest.fail("Chromium is required in CI (.ci/run installs Debian's chromium)")
    pytest.skip("Chromium not found: install Debian's chromium to run the browser test")


def _screenshot(browser, page, t, out):
    """Screenshot of ``page`` showing the animation at time ``t`` (s), as an RGB array."""
    from PIL import Image

    profile = out.with_suffix(".profile")
    png = out.with_suffix(".png")
    subprocess.run(
        [
            browser,
            "--headless",
            "--no-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--proxy-server=127.0.0.1:9",  # any network fetch would fail
            f"--user-data-dir={profile}",
            "--window-size=800,600",
            "--virtual-time-budget=5000",
            f"--screenshot={png}",
            f"file://{page}#t={t}",
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )
    return np.asarray(Image.open(png).convert("RGB"), dtype=int)


def _mask(image, color, tol=40):
    """Pixels within ``tol`` of ``color`` in every channel."""
    return np.all(np.abs(image - color) < tol, axis=-1)


def test_html_animation_plays_in_headless_chromium(short_runs, tmp_path):
    browser = _chromium()
    page = ResultView(short_runs["case2"]).write_html(tmp_path / "case2.html")
    start = _screenshot(browser, page, 0.0, tmp_path / "start")
    end = _screenshot(browser, page, 1.5, tmp_path / "end")
    # Measured at 800 x 600 with this camera: link 1 covers 3.9-4.4 thousand pixels of its
    # blue, link 2 2.8 thousand of its orange; the grey background matches neither.
    for image in (start, end):
        assert 1500 < _mask(image, BLUE).sum() < 20000
        assert 1000 < _mask(image, ORANGE).sum() < 20000
    # where the arm moved between t = 0 and t = 1.5 s (measured: 5.7 and 6.7 thousand pixels)
    assert (_mask(start, ORANGE) ^ _mask(end, ORANGE)).sum() > 2000
    assert (_mask(start, BLUE) ^ _mask(end, BLUE)).sum() > 2000


def test_ur5_pose_animation_shows_its_meshes_and_frames_in_headless_chromium(tmp_path):
    from cartesian_smc.study import Scenario

    browser = _chromium()
    scenario = Scenario("case2", robot="ur5", duration=1.5,
                        trajectory={"kind": "circle", "orientation": {"kind": "axis"}})
    result = run(scenario)
    view = ResultView(result)  # the robot is rebuilt from the result's scenario
    page = view.write_html(tmp_path / "ur5.html")
    import meshcat

    vis = meshcat.Visualizer(window=SceneRecorder())
    view.animation(vis)
    paths = {umsgpack.unpackb(c)["path"] for c in vis.window.commands()}
    assert {f"/meshcat/{ROOT}/desired_frame", f"/meshcat/{ROOT}/actual_frame"} <= paths
    start = _screenshot(browser, page, 0.0, tmp_path / "start")
    end = _screenshot(browser, page, 1.2, tmp_path / "end")
    # Measured at 800 x 600: the UR5's blue joint covers (its meshes) 3.7-4.1 thousand
    # pixels, its dark grey links 2.7 thousand, 2.1 thousand of which move by t = 1.2 s.
    ur5_blue, dark = np.array([86, 118, 138]), np.array([40, 40, 40])
    for image in (start, end):
        assert 1000 < _mask(image, ur5_blue, 40).sum() < 30000
        assert 1000 < _mask(image, dark, 40).sum() < 60000
    assert (_mask(start, dark, 40) ^ _mask(end, dark, 40)).sum() > 500
