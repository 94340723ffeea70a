"""Lanes of priority in front of a pool: the most urgent waiting task goes first."""

import threading
from concurrent.futures import CancelledError, ThreadPoolExecutor

import pytest

from cartesian_smc.io.lanes import Lanes


def test_a_free_slot_takes_the_most_urgent_waiting_task_first_come_first_served():
    ran, gate = [], threading.Event()
    with ThreadPoolExecutor(1) as pool, Lanes(pool, 1) as lanes:
        first = lanes.lane(5).submit(gate.wait, 10)  # holds the only slot
        futures = [lanes.lane(p).submit(ran.append, name)
                   for p, name in ((2, "late"), (0, "urgent"), (1, "middle"), (0, "urgent too"))]
        gate.set()
        assert first.result(timeout=10) is True
        for future in futures:
            future.result(timeout=10)
    assert ran == ["urgent", "urgent too", "middle", "late"]


def test_at_most_slots_tasks_are_in_the_pool_at_once():
    lock, running, most = threading.Lock(), [0], [0]

    def task():
        with lock:
            running[0] += 1
            most[0] = max(most[0], running[0])
        threading.Event().wait(0.02)
        with lock:
            running[0] -= 1

    with ThreadPoolExecutor(4) as pool, Lanes(pool, 2) as lanes:
        for future in [lanes.lane(k % 3).submit(task) for k in range(12)]:
            future.result(timeout=10)
    assert most[0] == 2


def test_a_task_s_value_and_error_reach_its_future_and_an_error_frees_its_slot():
    with ThreadPoolExecutor(1) as pool, Lanes(pool, 1) as lanes:
        failed = lanes.lane(0).submit(int, "not a number")
        done = lanes.lane(0).submit(pow, 2, 10, 1000)
        with pytest.raises(ValueError, match="not a number"):
            failed.result(timeout=10)
        assert done.result(timeout=10) == 24


def test_leaving_the_lanes_cancels_what_still_waits():
    gate = threading.Event()
    with ThreadPoolExecutor(1) as pool:
        with Lanes(pool, 1) as lanes:
            running = lanes.lane(0).submit(gate.wait, 10)
            waiting = lanes.lane(0).submit(int, "7")
        gate.set()
        assert running.result(timeout=10) is True
    assert waiting.cancelled()
    with pytest.raises(CancelledError):
        waiting.result(timeout=0)


def test_a_task_the_pool_refuses_ends_with_the_pool_s_error():
    pool = ThreadPoolExecutor(1)
    pool.shutdown()
    with Lanes(pool, 1) as lanes:
        refused = lanes.lane(0).submit(int, "7")
        with pytest.raises(RuntimeError, match="shutdown"):
            refused.result(timeout=10)
        assert lanes.lane(0).submit(int, "8").exception(timeout=10) is not None  # slot freed
