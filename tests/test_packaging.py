"""The package, URDF included, works from a non-editable wheel install."""

import os
import site
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_wheel_install_loads_the_arm_outside_the_source_tree(tmp_path):
    pytest.importorskip("hatchling")
    wheels = tmp_path / "wheels"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            str(ROOT),
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(wheels),
        ],
        check=True,
    )
    (wheel,) = wheels.glob("cartesian_smc-*.whl")
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=False).create(env_dir)
    python = env_dir / "bin" / "python"
    purelib = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    # see this interpreter's dependencies (Pinocchio, NumPy...) without reinstalling them
    outer = [p for p in site.getsitepackages() if Path(p).is_dir()]
    (Path(purelib) / "outer_site.pth").write_text(
        "".join(f"import site; site.addsitedir({p!r})\n" for p in outer)
    )
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--no-deps",
            "-q",
            str(wheel),
        ],
        check=True,
    )
    code = (
        "import cartesian_smc, pathlib;"
        "arm = cartesian_smc.paper_arm();"
        "print(pathlib.Path(cartesian_smc.__file__).resolve());"
        "print(cartesian_smc.urdf_path().resolve());"
        "print(arm.position([0.0, 0.0]).tolist())"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = subprocess.run(
        [python, "-c", code], check=True, capture_output=True, text=True, cwd=tmp_path, env=env
    ).stdout.split("\n")
    package, urdf, tip = out[0], out[1], out[2]
    assert package.startswith(str(env_dir.resolve())), package
    assert urdf.startswith(str(env_dir.resolve())) and urdf.endswith("planar_2dof.urdf"), urdf
    assert tip == "[0.85, 0.0]"
