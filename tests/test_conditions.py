"""Realistic conditions: noise, saturation, digital control, payload, friction."""

import numpy as np
import pytest

from cartesian_smc.sim.conditions import Conditions, Plant
from cartesian_smc.study import Scenario, paper_experiments, run

#: Short runs keep these tests quick; the effects show within half a second.
SHORT = {"duration": 0.5}


@pytest.fixture(scope="module")
def case2():
    return paper_experiments()["case2"].replace(gains={"gamma_p": 5.0}, **SHORT)


def test_noise_is_seeded(case2):
    noisy = case2.replace(noise_q=1e-4, noise_v=1e-3, noise_seed=7)
    a, b = run(noisy), run(noisy)
    c = run(noisy.replace(noise_seed=8))
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.u, b.u)
    assert np.abs(a.u - c.u).max() > 1e-3  # N·m: another draw, another torque
    assert np.abs(a.u - run(case2).u).max() > 1e-3


def test_saturation_never_exceeds_the_urdf_limits():
    # Case 1 with Table 2's gains asks for about 1060 N·m at the start (measured)
    scenario = paper_experiments()["case1"].replace(saturate=True, **SHORT)
    result = run(scenario)
    limit = np.array([200.0, 100.0])  # the URDF's effort limits
    assert np.all(np.abs(result.u) <= limit)
    assert np.any(np.isclose(np.abs(result.u), limit).any(axis=1))  # it did saturate
    assert np.abs(run(scenario.replace(saturate=False)).u).max() > 1000


def test_saturated_sliding_laws_take_their_compiled_stages(monkeypatch):
    """Case 2 and the TBG under saturation alone step through the compiled stages, u clipped
    before ABA and recorded clipped: the Python loop's run to rounding (1e-12 N·m, 1e-15 m
    measured), alone as in a batch, bit for bit (a run under other conditions of the same
    timing takes a batch of its own)."""
    import cartesian_smc.sim.realistic as realistic
    import cartesian_smc.sim.steppers as steppers
    from cartesian_smc.study import run_batch

    gains = {"K_d": (800.0, 320.0), "alpha": (200.0, 200.0)}  # joint 2 asks for 140 N·m
    scenarios = [paper_experiments()[c].replace(gains=gains, saturate=True, **SHORT)
                 for c in ("case2", "tbg")]
    calls = []
    monkeypatch.setattr(realistic, "staged", lambda *a, **k: calls.append(k["limit"])
                        or steppers.staged(*a, **k))
    noisy = scenarios[0].replace(noise_q=1e-4)  # beside it, in a batch of its own
    batched = run_batch(scenarios + [scenarios[0].replace(name="again"), noisy])
    assert [np.atleast_2d(limit)[0].tolist() for limit in calls] == [[200.0, 100.0]] * 2
    np.testing.assert_array_equal(run(scenarios[0]).u, batched[0].u)
    monkeypatch.setattr(realistic, "saturated_only", lambda conditions: False)
    for scenario, fast in zip(scenarios, batched, strict=False):
        loop = run(scenario)
        assert np.abs(loop.u).max(axis=0)[1] == pytest.approx(100.0)  # it saturates
        np.testing.assert_allclose(fast.u, loop.u, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fast.q, loop.q, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(batched[2].u, batched[0].u)


@pytest.mark.parametrize("controller", ["case1", "case2"])
def test_digital_controller_approaches_the_continuous_one(controller):
    """Halving the control period halves the deviation (first order, ratios 1.9-2.0 measured)."""
    base = paper_experiments()[controller].replace(duration=0.5, dt=2.5e-4)
    if controller == "case2":
        base = base.replace(gains={"gamma_p": 5.0}, sign="smooth", sign_width=0.01)
    continuous = run(base)
    deviation = [
        np.abs(run(base.replace(control_dt=T)).x - continuous.x).max() for T in (2e-3, 1e-3, 5e-4)
    ]
    assert deviation[0] > 1.6 * deviation[1] > 1.6**2 * deviation[2]
    assert deviation[2] < 1e-3  # m


def test_digital_controller_holds_the_torque_between_samples(case2):
    result = run(case2.replace(control_dt=5e-3))
    blocks = result.u[:-1].reshape(-1, 5, 2)  # 5 plant steps per control period
    np.testing.assert_array_equal(blocks, np.repeat(blocks[:, :1], 5, axis=1))
    odd = run(case2.replace(control_dt=3e-3, duration=0.5))  # 500 steps: the last is held
    np.testing.assert_array_equal(odd.u[-1], odd.u[-2])


def test_payload_changes_the_true_plant_from_its_time_on(case2):
    """Before its time the loaded run is the ideal one: to rounding, since the ideal run takes
    Case 2's compiled stages and realistic conditions the Python loop (2.2e-16 m measured)."""
    ideal = run(case2)
    loaded = run(case2.replace(payload_mass=3.0, payload_time=0.25))
    k = int(np.searchsorted(ideal.t, 0.25))
    np.testing.assert_allclose(loaded.x[: k + 1], ideal.x[: k + 1], rtol=0, atol=1e-14)
    assert np.abs(loaded.x[k + 5 :] - ideal.x[k + 5 :]).max() > 1e-6


def test_friction_acts_in_the_true_plant(arm):
    plant = Plant(arm, Conditions(viscous=(2.0, 1.0), coulomb=0.5))
    q, v, u = np.array([0.2, 0.9]), np.array([0.7, -0.3]), np.array([3.0, -1.0])
    friction = np.array([2.0 * 0.7, 1.0 * -0.3]) + 0.5 * np.sign(v)
    np.testing.assert_allclose(plant.acceleration(arm, q, v, u), arm.aba(q, v, u - friction))


@pytest.mark.parametrize(
    "changes, match",
    [
        ({"noise_q": -1e-3}, "noise_q"),
        ({"control_dt": 1.5e-3}, "multiple"),
        ({"control_dt": 0.0}, "control_dt"),
        ({"payload_mass": float("nan")}, "payload_mass"),
    ],
)
def test_bad_conditions_are_refused_at_the_scenario(changes, match):
    with pytest.raises(ValueError, match=match):
        Scenario("case2").replace(**changes)


def test_negative_friction_is_refused(arm):
    with pytest.raises(ValueError, match="viscous"):
        Plant(arm, Conditions(viscous=-1.0))
