"""The compiled kernels cache per version of their sources, so an update never loads old code."""

import importlib
import inspect
import json
import os
import shutil
import subprocess
import sys

import numba
import pytest
from numba.core import config
from numba.core.registry import CPUDispatcher

from cartesian_smc.numerics.kernels import cache


def _kernels():
    """Every numba dispatcher defined in a kernel module of :data:`cache.SOURCES`."""
    root = next(p for p in cache.SOURCES[0].parents if p.name == "cartesian_smc").parent
    found = []
    for path in cache.SOURCES:
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            continue
        module = importlib.import_module(".".join(parts))
        found += [
            value for value in vars(module).values()
            if isinstance(value, CPUDispatcher) and inspect.getmodule(value.py_func) is module
        ]
    return found


def test_every_kernel_caches_into_the_folder_of_its_sources():
    kernels = _kernels()
    names = {k.py_func.__name__ for k in kernels}
    assert {"sliding_stage", "row_task", "row_factor", "rk4_sum", "task_rows"} <= names
    assert cache.FOLDER is not None and cache.source_hash(cache.SOURCES) in cache.FOLDER
    for kernel in kernels:
        assert kernel._cache._impl.locator.get_cache_path().startswith(cache.FOLDER), kernel


def test_a_change_in_any_kernel_source_names_another_folder(tmp_path):
    copies = []
    for path in cache.SOURCES:
        copy = tmp_path / path.name
        shutil.copyfile(path, copy)
        copies.append(copy)
    before = cache.source_hash(copies)
    assert before == cache.source_hash(cache.SOURCES)
    lu = next(c for c in copies if c.name == "lu.py")  # a module others inline
    lu.write_bytes(lu.read_bytes().replace(b"ITERATIONS = 5", b"ITERATIONS = 6"))
    assert cache.source_hash(copies) != before


def test_a_function_of_ones_own_keeps_numbas_cache_setting(tmp_path, monkeypatch):
    monkeypatch.setattr(config, "CACHE_DIR", "")
    kernel = cache.njit(lambda x: x + 1)
    assert config.CACHE_DIR == ""  # restored after the package's kernel was decorated
    own = numba.njit(cache=False)(lambda x: x + 2)
    assert kernel(1) == 2 and own(1) == 3


_WARMUP = r"""
import json, os, sys, time
from cartesian_smc.control.adaptive_kernels import adaptive_stage
from cartesian_smc.control.sliding_kernels import sliding_stage
from cartesian_smc.study import warmup

def no_child():
    try:
        os.waitpid(-1, os.WNOHANG)
    except ChildProcessError:
        return True
    return False

specs = [g.kernel for g in warmup.CHILD]
out = {"cached_before": any(warmup.cached(s) for s in specs)}
start = time.perf_counter()
try:
    with warmup.compiling():
        time.sleep(1.0)  # the child is compiling
        raise KeyboardInterrupt
except KeyboardInterrupt:
    out["interrupted_s"] = time.perf_counter() - start
out["no_child_after_interrupt"] = no_child()
with warmup.compiling():
    pass  # all of it in the child
out["no_child_after_wait"] = no_child()
out["cached_after"] = all(warmup.cached(s) for s in specs)
out["warm_starts_none"] = warmup._start(warmup.CHILD) == []
warmup.sliding_stages()  # the stages called here: loaded from the children's cache entries
warmup.adaptive_stages()
out["hits"] = [sum(k.stats.cache_hits.values()) for k in (sliding_stage, adaptive_stage)]
out["misses"] = [sum(k.stats.cache_misses.values()) for k in (sliding_stage, adaptive_stage)]
print(json.dumps(out))
"""


@pytest.mark.slow
def test_the_warmup_children_compile_the_stages_into_the_cache_and_leave_no_process(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    done = subprocess.run([sys.executable, "-c", _WARMUP], env=env, capture_output=True,
                          text=True, timeout=600, check=True)
    out = json.loads(done.stdout.strip().splitlines()[-1])
    assert out == {**out, "cached_before": False, "no_child_after_interrupt": True,
                   "no_child_after_wait": True, "cached_after": True,
                   "warm_starts_none": True, "hits": [1, 1], "misses": [0, 0]}
    assert out["interrupted_s"] < 5  # killed at once, not waited for
    assert (tmp_path / f"cartesian_smc-{cache.source_hash(cache.SOURCES)}").is_dir()
