"""Cutting a sweep's points into batches that share the workers' time about equally.

Points that can share a lockstep batch (same controller, robot, task, step
and length) are kept together; :func:`chunks` cuts them, in that order, into
as few batches as keep the workers' estimated shares (:data:`STEP_COST_US`,
measured) about equal, so that the workers of a sweep finish together without
paying a batch's fixed cost per step more often than that needs.
"""

from __future__ import annotations

import math

#: Most points simulated together in one batch (one task of a worker).
BATCH_SIZE = 64


#: CPU cost (µs) of one RK4 step of a lockstep batch of B runs of each controller, as
#: (fixed, per run): fixed + B × per run, from the process time of batches of B = 2 and 64
#: runs of 0.5 s with their own errors on the paper's arm (``run_batch``, builds excluded;
#: this project's 2-core machine at load 4, with the compiled task kinematics).  Only to cut
#: batches; a controller not listed counts as :data:`DEFAULT_STEP_COST_US`.
STEP_COST_US = {
    "case1": (355.0, 49.0),
    "case2": (278.0, 12.3),
    "tbg": (241.0, 11.5),
    "osc": (247.0, 29.8),
    "jt_pd": (145.0, 22.9),
    "smc_bl": (286.0, 54.8),
    "adaptive_jacobian": (607.0, 109.3),
    "joint_pd": (249.0, 22.0),
}
DEFAULT_STEP_COST_US = (300.0, 50.0)


def _alike(point) -> tuple:
    """What lets points share a lockstep batch (and then its fixed cost)."""
    s = point.scenario
    return (point.controller, s.robot, s.task, s.dt, s.duration)


def _cost(point, alone: bool) -> float:
    """Estimated cost (µs) of a point: alone (a batch of its own) or joining alike points."""
    fixed, per_run = STEP_COST_US.get(point.controller, DEFAULT_STEP_COST_US)
    steps = point.scenario.duration / point.scenario.dt
    return steps * (per_run + fixed * alone)


def chunks(points, workers: int, batch_size: int = BATCH_SIZE) -> list:
    """The points cut into batches: alike points together, the workers' shares about equal.

    Points are ordered by what lets them share a lockstep batch (controller,
    robot, task, step and length), then cut, in that order, into batches of at
    most ``batch_size`` points.  Every cut inside alike points costs: the batch
    after it pays the fixed cost of each step again (:data:`STEP_COST_US`).
    The candidates: for each number of batches, from the fewest that hold the
    points to two per worker more, the cut whose largest estimated cost is the
    smallest; and each kind of alike points in a batch of its own.  Each is
    dealt to the workers, each batch in turn to the least loaded one, costliest
    first; the candidate whose most loaded worker has the least to do wins (on a
    tie, the one with the most batches, whose rows are written sooner).  The
    costliest batches come first, so that the workers finish together.
    """
    if not points:
        return []
    workers = max(1, workers)
    alike = sorted(points, key=lambda p: (*_alike(p), p.index))
    alone = [_cost(p, True) for p in alike]
    joining = _marginal_costs(alike)

    def cut(limit):  # the batches in order, each up to ``limit`` µs (or one point)
        starts, cost, size = [0], alone[0], 1
        for k in range(1, len(alike)):
            if cost + joining[k] > limit or size == batch_size:
                starts.append(k)
                cost, size = alone[k], 1
            else:
                cost, size = cost + joining[k], size + 1
        return starts

    def batches(count):  # bisect the smallest limit giving ≤ count batches
        low, high = max(alone), sum(alone)
        while high - low > 1e-3 * low:
            middle = (low + high) / 2
            low, high = (low, middle) if len(cut(middle)) <= count else (middle, high)
        starts = [*cut(high), len(alike)]
        return [alike[i:j] for i, j in zip(starts, starts[1:], strict=False)]

    fewest = math.ceil(len(alike) / batch_size)
    candidates = [batches(count) for count in range(fewest, fewest + 2 * workers + 1)]
    whole = []  # each kind of alike points a batch of its own (cut only at batch_size)
    for k, point in enumerate(alike):
        if k == 0 or _alike(point) != _alike(alike[k - 1]) or len(whole[-1]) == batch_size:
            whole.append([])
        whole[-1].append(point)
    candidates.append(whole)
    busiest = [_busiest(b, workers) for b in candidates]
    least = min(busiest)  # on a tie (to rounding), the most batches: rows written sooner
    best = max((b for b, cost in zip(candidates, busiest, strict=True)
                if cost <= least * (1 + 1e-9)), key=len)
    return sorted(best, key=lambda b: -batch_cost(b))


def _busiest(batches, workers: int) -> float:
    """Estimated cost (µs) of the most loaded worker, the batches dealt costliest first."""
    loads = [0.0] * workers
    for cost in sorted((batch_cost(b) for b in batches), reverse=True):
        loads[loads.index(min(loads))] += cost
    return max(loads)


def _marginal_costs(points) -> list:
    """Each point's cost (µs) in a batch of ``points`` in order: alone after unlike ones."""
    return [_cost(p, k == 0 or _alike(p) != _alike(points[k - 1])) for k, p in enumerate(points)]


def batch_cost(batch) -> float:
    """Estimated cost (µs) of a batch of points (ordered as :func:`chunks` orders them)."""
    return sum(_marginal_costs(batch))
