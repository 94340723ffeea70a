"""Metrics on synthetic results with known answers."""

import json

import numpy as np
import pytest

from cartesian_smc.io.result import Result
from cartesian_smc.study.metrics import (
    chattering,
    control_energy,
    settling_time,
    strict_json,
    summarize,
)
from cartesian_smc.study.ripple import ripple_moves


def _result(t, err, u, period=None, limits=(200.0, 100.0)):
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
        scenario={"period": period} if period else {},
        effort_limit=list(limits),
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


def test_ripple_measures_a_known_oscillation_on_a_tracking_torque():
    """A 1/3 Hz tracking torque (the circle's fundamental) with a 23 Hz, 2 N·m ripple."""
    t = np.linspace(0, 3, 3001)
    tracking = 10 * np.sin(2 * np.pi * t / 3) + 3 * np.cos(2 * np.pi * 2 * t / 3)
    ripple = 2.0 * np.sin(2 * np.pi * 23 * t)
    u = np.column_stack([tracking + ripple, tracking])
    c = chattering(_result(t, 0 * t, u, period=3.0))
    assert c["ripple_cutoff_Hz"] == pytest.approx(10 / 3)  # a decade above 1/3 Hz
    steady = t >= 2.0
    assert c["ripple_rms_Nm"][0] == pytest.approx(2 / np.sqrt(2), rel=0.02)
    assert c["ripple_peak_to_peak_Nm"][0] == pytest.approx(4.0, rel=0.02)
    assert c["ripple_frequency_Hz"][0] == pytest.approx(23, abs=1.0)
    assert steady.sum() > 900
    assert c["ripple_fraction"][0] == pytest.approx(4.0 / 200.0, rel=0.02)  # p-p / limit
    # the tracking torque alone (fundamental and second harmonic) has no ripple
    # measured 0.0086 N·m RMS: the edge of the run leaks a little
    assert c["ripple_rms_Nm"][1] < 0.02 and c["ripple_fraction"][1] < 1e-3
    assert c["chatters"]  # 4 N·m p-p: 2 % of the 200 N·m limit
    assert not chattering(_result(t, 0 * t, np.column_stack([tracking, tracking]), 3.0))[
        "chatters"
    ]


def test_chattering_separates_smooth_from_switching_torques():
    t = np.linspace(0, 3, 3001)
    smooth = np.column_stack([np.sin(2 * np.pi * t), 5 * np.ones_like(t)])
    switching = np.column_stack([np.sign(np.sin(2 * np.pi * 200 * t)), np.sin(2 * np.pi * t)])
    c_smooth = chattering(_result(t, 0 * t, smooth, period=1.0))
    c_switch = chattering(_result(t, 0 * t, switching, period=1.0))
    assert c_smooth["ripple_fraction"][0] < 1e-5 and c_switch["ripple_fraction"][0] > 0.009
    assert c_switch["total_variation"][0] > 100 * c_smooth["total_variation"][0]
    # total variation of sin(2πt) over 3 s: 4 per period, 3 periods -> 12 / 3 s = 4 N·m/s
    assert c_smooth["total_variation"][0] == pytest.approx(4.0, rel=1e-3)


def test_summary_is_strict_json_and_flags_effort_limits():
    t = np.linspace(0, 2, 2001)
    err = 0.01 + 0 * t  # never within 1 mm: settling time NaN
    r = _result(t, err, np.column_stack([np.full(2001, 150.0), np.full(2001, 50.0)]))
    s = summarize(r, limits=[200.0, 40.0])
    assert np.isnan(s["settling_time_s"])
    assert s["peak_over_limit"] == [0.75, 1.25] and s["exceeds_effort_limit"]
    text = strict_json(s)
    parsed = json.loads(text, parse_constant=lambda c: pytest.fail(f"bare {c} in JSON"))
    assert parsed["settling_time_s"] is None


def test_control_energy_and_summary():
    t = np.linspace(0, 2, 2001)
    r = _result(t, 0 * t, np.full((2001, 2), 3.0))
    assert control_energy(r) == pytest.approx(2 * 9 * 2)
    s = summarize(r)
    assert s["peak_torque_Nm"] == [3.0, 3.0] and s["rms_error_m"] == 0.0


def test_the_chattering_flag_does_not_contain_the_static_load():
    """The same ripple on a static load of 0 or 80 N·m (a gravity reading): the same verdict."""
    t = np.linspace(0, 3, 3001)
    ripple = 0.75 * np.sin(2 * np.pi * 23 * t)  # 1.5 N·m p-p: 0.75 % of 200 N·m, 1.5 % of 100
    tracking = 3 * np.sin(2 * np.pi * t / 3)
    verdicts = []
    for load in (0.0, 80.0):
        u = np.column_stack([load + tracking + ripple, load / 4 + tracking + ripple])
        c = chattering(_result(t, 0 * t, u, period=3.0))
        verdicts.append((c["chatters"], *np.round(c["ripple_fraction"], 4)))
    assert verdicts[0] == verdicts[1] == (True, 0.0075, 0.015)  # joint 2 is over 1 %
    # without effort limits no joint is judged
    quiet = chattering(_result(t, 0 * t, np.column_stack([ripple, ripple]), 3.0, limits=()))
    assert not quiet["chatters"] and np.all(np.isnan(quiet["ripple_fraction"]))


def test_total_variation_separates_the_transient_from_the_steady_state():
    t = np.linspace(0, 3, 3001)
    u = np.where(t < 0.1, 1000.0 * (1 - t / 0.1), 0.0) + np.sin(2 * np.pi * t / 3)
    c = chattering(_result(t, 0 * t, np.column_stack([u, u]), period=3.0))
    # 1000 N·m ramped down in 0.1 s, within the first 0.3 s: 1000 / 0.3 s plus the sine's share
    assert c["total_variation_transient"][0] == pytest.approx(1000 / 0.3, rel=0.01)
    # over the last third (t ≥ 2 s) only the sine: from sin(4π/3) down to −1, up to 0, in 1 s
    assert c["total_variation_steady"][0] == pytest.approx(2 - np.sin(np.pi / 3), rel=0.01)


def test_a_ripple_that_moves_with_the_step_is_numerical():
    assert not ripple_moves([1.69, 0.28], [16, 16], [1.72, 0.27], [17, 17])  # Case 2, γ_p = 5
    assert ripple_moves([1.31, 0.71], [91, 333], [0.82, 0.39], [154, 657])  # the tuned TBG
    assert ripple_moves([1.0], [10.0], [1.0], [20.0])  # the frequency alone
    assert not ripple_moves([0.0, np.nan], [np.nan, np.nan], [0.0, np.nan], [np.nan, np.nan])
