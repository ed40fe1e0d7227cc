"""Sweeps on a LocalCluster: the same rows as each variant alone in this process; invalid
variants recorded; resume after an interruption, a failing batch or a killed worker.

The variants use the numpy engine: the compiled engine's JIT would be paid again by
every worker process (and by a restarted one), which is what a sweep amortises, not
what these tests are about."""
from __future__ import annotations

import functools
from collections import Counter

import pytest

from grmtool.sweep import evaluate_variant, plan_sweep, run_sweep
from grmtool.sweep.run import with_engine

from sweep_helpers import N_VARIANTS, comparable, fail_at, kill_once, write_sweep

ENGINE = "numpy"
pytestmark = pytest.mark.slow        # a local Dask cluster per module


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    return plan_sweep(write_sweep(tmp_path_factory.mktemp("sweep")))


@pytest.fixture(scope="module")
def reference(plan):
    """Each variant run alone, in this process."""
    ctx = with_engine(plan.context, ENGINE)
    return comparable([evaluate_variant(ctx, v) for v in plan.variants])


def parts_of(out):
    return sorted((out / "parts").iterdir())


def test_same_rows_as_in_process(client, plan, reference, tmp_path):
    out = tmp_path / "out"
    o = run_sweep(plan, out, client=client, engine=ENGINE, batch_size=5)
    assert plan.n == N_VARIANTS
    assert o.complete and not o.failed and o.ran == N_VARIANTS
    assert comparable(o.rows) == reference
    assert len(parts_of(out)) == -(-N_VARIANTS // 5)           # one part per batch
    assert not [p for p in out.rglob("*.tmp")]


def test_invalid_variants_are_rows(client, plan, tmp_path):
    o = run_sweep(plan, tmp_path / "out", client=client, engine=ENGINE)
    counts = Counter(r["status"] for r in o.rows)
    assert counts == {"ok": 24, "invalid": 24}
    for r in o.rows:
        bad = r["gears.g67.teeth"] == [22, 40]
        assert (r["status"] == "invalid") == bad
        if bad:
            assert "gears.g67.teeth" in r["error"] and "22:40" in r["error"]
            assert r["rms_torque.M1"] is None
        else:
            assert r["error"] is None and r["rms_torque.M1"] > 0


def test_resume_after_interruption(client, plan, reference, tmp_path):
    out = tmp_path / "out"
    first = run_sweep(plan, out, client=client, engine=ENGINE, batch_size=4, stop_after=3)
    assert first.interrupted and 12 <= len(first.rows) < N_VARIANTS
    n_parts = len(parts_of(out))
    second = run_sweep(plan, out, client=client, engine=ENGINE, batch_size=4, resume=True)
    assert second.skipped == len(first.rows)
    assert second.ran == N_VARIANTS - len(first.rows)
    assert [r["variant"] for r in second.rows] == list(range(N_VARIANTS))   # no duplicates
    assert comparable(second.rows) == reference
    assert len(parts_of(out)) > n_parts
    third = run_sweep(plan, out, client=client, engine=ENGINE, resume=True)
    assert third.ran == 0 and third.skipped == N_VARIANTS


def test_failed_batch_then_resume(client, plan, reference, tmp_path):
    out = tmp_path / "out"
    o = run_sweep(plan, out, client=client, engine=ENGINE, batch_size=4,
                  on_variant=functools.partial(fail_at, 21))
    assert len(o.failed) == 1
    ids, message = o.failed[0]
    assert ids == [20, 21, 22, 23] and "simulated crash at variant 21" in message
    assert len(o.rows) == N_VARIANTS - 4 and not o.complete
    o2 = run_sweep(plan, out, client=client, engine=ENGINE, resume=True)
    assert o2.ran == 4 and o2.complete
    assert comparable(o2.rows) == reference


def test_killed_worker(client, plan, reference, tmp_path):
    """A worker process that dies mid-batch: the scheduler re-runs its work on the other
    worker (and on the restarted one), and the table is whole, without duplicates."""
    marker = tmp_path / "killed"
    o = run_sweep(plan, tmp_path / "out", client=client, engine=ENGINE, batch_size=4,
                  on_variant=functools.partial(kill_once, str(marker), 13))
    assert marker.exists()                                      # a worker did die
    assert not o.failed and o.complete
    assert comparable(o.rows) == reference
