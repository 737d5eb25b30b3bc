"""Threaded batches: large batches split across a thread pool give the single-threaded numbers.

Results are compared bit for bit (``np.array_equal``) with ``ILC_THREADS=1``; no timing here.
"""

import multiprocessing
import os
import threading

import numpy as np
import pytest
from conftest import model

from generated import _backends

THRESHOLD = 2 * _backends.CHUNK_MIN_ITEMS  # the smallest batch that splits
N = 3 * THRESHOLD + 7  # not divisible by 2, 3 or 4


def c_model(name):
    gen = model(name)
    gen.dynamics(np.zeros(gen.n_x), np.zeros(gen.n_u))  # load the back end
    if gen.backend != "c":
        pytest.skip("no C compiler: the CasADi back end does not thread")
    return gen


def states(gen, n, rng):
    return rng.uniform(-1.0, 1.0, size=(n, gen.n_x)), rng.uniform(-1.0, 1.0, size=(n, gen.n_u))


@pytest.fixture
def spy(monkeypatch):
    """The chunk indices handed to the thread pool, in order."""
    chunks = []
    pool = _backends._executor()

    class Counting:
        def submit(self, fn, k):
            chunks.append(k)
            return pool.submit(fn, k)

    monkeypatch.setattr(_backends, "_executor", Counting)
    return chunks


def single_threaded(monkeypatch, fn, *args, **params):
    monkeypatch.setenv("ILC_THREADS", "1")
    out = fn(*args, **params)
    monkeypatch.delenv("ILC_THREADS")
    return out


@pytest.mark.parametrize("name", ["compass_gait", "five_link"])
@pytest.mark.parametrize("threads", ["2", "3", "4"])
def test_threaded_dynamics_equals_single_threaded(name, threads, rng, monkeypatch, spy):
    gen = c_model(name)
    x, u = states(gen, N, rng)
    want = single_threaded(monkeypatch, gen.dynamics, x, u)
    assert spy == []
    monkeypatch.setenv("ILC_THREADS", threads)
    got = gen.dynamics(x, u)
    assert spy == list(range(1, int(threads)))  # the caller runs chunk 0 itself
    assert got.shape == (N, gen.n_x) and np.array_equal(got, want)
    # A broadcast input (one u for every state) and non-default parameters.
    u0 = u[0]
    want = single_threaded(monkeypatch, gen.dynamics, x, u0, g=9.0)
    monkeypatch.setenv("ILC_THREADS", threads)
    assert np.array_equal(gen.dynamics(x, u0, g=9.0), want)
    for i in (0, N // 2, N - 1):  # and each row is the one-state call
        assert np.array_equal(want[i], gen.dynamics(x[i], u0, g=9.0))


def test_several_outputs_and_a_batch_of_scalars(rng, monkeypatch):
    gen = c_model("compass_gait")
    x, u = states(gen, N, rng)
    h = rng.uniform(1e-4, 1e-2, size=N)
    want = single_threaded(monkeypatch, gen.rk4_step_sens, x, u, h)
    monkeypatch.setenv("ILC_THREADS", "3")
    got = gen.rk4_step_sens(x, u, h)
    assert len(got) == 3
    assert all(np.array_equal(a, b) for a, b in zip(got, want, strict=True))


def test_small_batches_stay_on_the_calling_thread(rng, monkeypatch, spy):
    gen = c_model("compass_gait")
    monkeypatch.setenv("ILC_THREADS", "4")
    x, u = states(gen, THRESHOLD - 1, rng)
    got = gen.dynamics(x, u)
    assert spy == []
    assert np.array_equal(got, single_threaded(monkeypatch, gen.dynamics, x, u))
    # Just above it: chunks of at least CHUNK_MIN_ITEMS, so two of them.
    monkeypatch.setenv("ILC_THREADS", "4")
    x, u = states(gen, THRESHOLD + 1, rng)
    got = gen.dynamics(x, u)
    assert spy == [1]
    assert np.array_equal(got, single_threaded(monkeypatch, gen.dynamics, x, u))


def test_ilc_threads_1_is_one_chunk(rng, monkeypatch, spy):
    gen = c_model("compass_gait")
    monkeypatch.setenv("ILC_THREADS", "1")
    x, u = states(gen, N, rng)
    gen.dynamics(x, u)
    assert spy == []


def test_thread_count_from_the_environment(monkeypatch):
    monkeypatch.setenv("ILC_THREADS", "3")
    assert _backends.batch_threads() == 3
    monkeypatch.delenv("ILC_THREADS")
    assert _backends.batch_threads() >= 1
    for bad in ("0", "-2", "many"):
        monkeypatch.setenv("ILC_THREADS", bad)
        with pytest.raises(ValueError, match="ILC_THREADS"):
            _backends.batch_threads()


def test_concurrent_callers_get_their_own_results(rng, monkeypatch):
    gen = c_model("five_link")
    batches = [states(gen, N, rng) for _ in range(4)]
    wants = [single_threaded(monkeypatch, gen.dynamics, x, u) for x, u in batches]
    monkeypatch.setenv("ILC_THREADS", "3")
    start = threading.Barrier(len(batches))
    results = [[] for _ in batches]

    def caller(k):
        start.wait()
        x, u = batches[k]
        for _ in range(5):
            results[k].append(gen.dynamics(x, u))
            results[k].append(gen.dynamics(x[k], u[k]))  # single calls mixed in

    threads = [threading.Thread(target=caller, args=(k,)) for k in range(len(batches))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k, want in enumerate(wants):
        assert len(results[k]) == 10
        for got in results[k][::2]:
            assert np.array_equal(got, want)
        for got in results[k][1::2]:
            assert np.array_equal(got, want[k])


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")
def test_a_forked_child_starts_its_own_pool(rng, monkeypatch):
    gen = c_model("compass_gait")
    monkeypatch.setenv("ILC_THREADS", "2")
    x, u = states(gen, N, rng)
    want = gen.dynamics(x, u)  # the pool has a thread now, which a child does not inherit

    def child():
        assert np.array_equal(gen.dynamics(x, u), want)

    proc = multiprocessing.get_context("fork").Process(target=child)
    proc.start()
    proc.join(60)
    if proc.is_alive():
        proc.kill()
        pytest.fail("the forked child's threaded batch hung")
    assert proc.exitcode == 0
