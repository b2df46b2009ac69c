"""The engine runs its worker processes with one thread per BLAS / OpenMP pool (issue 9).

The workers already fill every core, so a multi-threaded BLAS inside each one only oversubscribes
the machine; the serial backend runs in the user's process and leaves its limits alone.
"""

import os
import textwrap

import pytest

import threadpoolctl  # noqa: F401  (a declared dependency: fail, not skip, without it)

from nrotor.design import engine
from nrotor.design.engine import run_tasks
from nrotor.design.store import ResultStore

# Task functions the spawned workers can import (they inherit PYTHONPATH)
TASK_MODULE = textwrap.dedent('''
    import os
    import sys

    def pools(ctx, i):
        import numpy as np
        import scipy.linalg               # scipy's own OpenBLAS, loaded inside the task
        scipy.linalg.expm(np.eye(3) * 0.1)
        from threadpoolctl import threadpool_info
        return {"pid": os.getpid(), "pools": threadpool_info(),
                "env": {k: os.environ.get(k) for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                       "MKL_NUM_THREADS")}}
''')


@pytest.fixture()
def taskmod(tmp_path, monkeypatch):
    d = tmp_path / "mods"
    d.mkdir()
    (d / "nrotor_thread_tasks.py").write_text(TASK_MODULE)
    monkeypatch.syspath_prepend(str(d))
    monkeypatch.setenv("PYTHONPATH", str(d) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    import importlib
    return importlib.import_module("nrotor_thread_tasks")


def _blas(pools):
    return [p for p in pools if p["user_api"] in ("blas", "openmp")]


def test_local_workers_run_one_thread_per_blas_pool(tmp_path, taskmod, monkeypatch):
    # a user who asked for more threads: the workers are limited all the same
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")
    monkeypatch.setenv("OMP_NUM_THREADS", "2")
    engine.shutdown_pools()          # fresh workers, started with this environment
    try:
        with ResultStore(tmp_path / "t.sqlite", "fp") as st:
            s = run_tasks([(f"t{i}", i) for i in range(8)], taskmod.pools, None, st, backend="local",
                          workers=2, chunk_size=1, progress=False)
            rows = [r for _, _, r in st.rows()]
    finally:
        engine.shutdown_pools()
    assert s.computed == 8 and s.errors == 0
    assert all(r["pid"] != os.getpid() for r in rows)      # really ran in worker processes
    for r in rows:
        pools = _blas(r["pools"])
        assert any(p["user_api"] == "blas" for p in pools)  # numpy's (and scipy's) BLAS were seen
        assert all(p["num_threads"] == 1 for p in pools), pools
        assert r["env"] == {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def test_dask_workers_run_one_thread_per_blas_pool(tmp_path, taskmod, monkeypatch):
    import dask
    import distributed  # a declared dependency

    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")
    monkeypatch.setenv("OMP_NUM_THREADS", "2")
    # a nanny sets the variables at 1 by default: without that, the workers inherit the 2 above
    with dask.config.set({"distributed.nanny.pre-spawn-environ": {}}):
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as cluster:
            with ResultStore(tmp_path / "d.sqlite", "fp") as st:
                s = run_tasks([(f"t{i}", i) for i in range(6)], taskmod.pools, None, st,
                              backend=cluster.scheduler_address, chunk_size=1, progress=False)
                rows = [r for _, _, r in st.rows()]
    assert s.backend == "dask" and s.computed == 6 and s.errors == 0
    for r in rows:
        assert r["pid"] != os.getpid()
        pools = _blas(r["pools"])
        assert any(p["user_api"] == "blas" for p in pools)
        # scipy's OpenBLAS, loaded inside the first task of a worker, is limited too
        assert all(p["num_threads"] == 1 for p in pools), pools
        assert r["env"]["OPENBLAS_NUM_THREADS"] == "1"


def test_serial_backend_leaves_the_parents_limits_alone(tmp_path, taskmod):
    import numpy  # noqa: F401  (loads the BLAS this test looks at)
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info, threadpool_limits

    def threads():
        return sorted((p["filepath"], p["num_threads"]) for p in _blas(threadpool_info()))

    with threadpool_limits(2):       # the user's choice (2 even on a 1-core machine: OpenBLAS accepts it)
        before = threads()
        env = {k: os.environ.get(k) for k in engine._THREAD_VARS}
        with ResultStore(tmp_path / "s.sqlite", "fp") as st:
            run_tasks([(f"t{i}", i) for i in range(3)], taskmod.pools, None, st, backend="serial",
                      progress=False)
            rows = [r for _, _, r in st.rows()]
        assert threads() == before
        assert {k: os.environ.get(k) for k in engine._THREAD_VARS} == env
        inside = sorted((p["filepath"], p["num_threads"]) for p in _blas(rows[0]["pools"]))
    assert rows[0]["pid"] == os.getpid()
    assert inside == before          # the tasks ran with the user's limits


def test_a_chunk_in_the_submitting_process_is_not_limited(taskmod):
    from threadpoolctl import threadpool_info, threadpool_limits
    with threadpool_limits(2):
        before = [p["num_threads"] for p in _blas(threadpool_info())]
        (_, _, r), = engine._evaluate_chunk_limited(taskmod.pools, None, [("k", 0, 0)], os.getpid())
        assert [p["num_threads"] for p in _blas(threadpool_info())] == before
    assert "error" not in r
