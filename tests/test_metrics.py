"""Metrics on synthetic results with known answers."""

import numpy as np
import pytest

from cartesian_smc.metrics import chattering, control_energy, settling_time, summarize
from cartesian_smc.result import Result


def _result(t, err, u):
    N = len(t)
    x_d = np.zeros((N, 2))
    return Result(
        t=t,
        q=np.zeros((N, 2)),
        v=np.zeros((N, 2)),
        x=np.column_stack([err, 0 * err]),
        xdot=np.zeros((N, 2)),
        x_d=x_d,
        xdot_d=x_d,
        u=u,
        z=np.zeros((N, 0)),
        controller="case2",
        robot="test",
    )


def test_settling_time_is_the_last_exit_from_the_band():
    t = np.linspace(0, 3, 3001)
    err = 0.1 * np.exp(-5 * t)  # 1 mm at t = ln(100)/5 = 0.921 s
    r = _result(t, err, np.zeros((3001, 2)))
    assert settling_time(r) == pytest.approx(np.log(100) / 5, abs=1e-3)
    bump = err.copy()
    bump[2000] = 0.01
    assert settling_time(_result(t, bump, np.zeros((3001, 2)))) == pytest.approx(2.001)
    assert np.isnan(settling_time(_result(t, 0 * t + 0.01, np.zeros((3001, 2)))))


def test_chattering_separates_smooth_from_switching_torques():
    t = np.linspace(0, 3, 3001)
    smooth = np.column_stack([np.sin(2 * np.pi * t), 5 * np.ones_like(t)])
    switching = np.column_stack([np.sign(np.sin(2 * np.pi * 200 * t)), np.sin(2 * np.pi * t)])
    c_smooth = chattering(_result(t, 0 * t, smooth))
    c_switch = chattering(_result(t, 0 * t, switching))
    assert c_smooth["hf_fraction"][0] < 1e-4 and c_switch["hf_fraction"][0] > 0.9
    assert c_switch["total_variation"][0] > 100 * c_smooth["total_variation"][0]
    # total variation of sin(2πt) over 3 s: 4 per period, 3 periods -> 12 / 3 s = 4 N·m/s
    assert c_smooth["total_variation"][0] == pytest.approx(4.0, rel=1e-3)


def test_control_energy_and_summary():
    t = np.linspace(0, 2, 2001)
    r = _result(t, 0 * t, np.full((2001, 2), 3.0))
    assert control_energy(r) == pytest.approx(2 * 9 * 2)
    s = summarize(r)
    assert s["peak_torque_Nm"] == [3.0, 3.0] and s["rms_error_m"] == 0.0
