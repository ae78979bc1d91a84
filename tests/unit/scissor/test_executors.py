"""Batching of designs for the workers (:mod:`bondlift.scissor.studies.executors`).

Pure functions on keys: no process is started. What must hold: batches never mix lifts
or tasks, every key leaves the queue exactly once per batch taken, a batch whose worker
died is run again one design at a time, and only a design that ran alone is charged.
"""

from bondlift.scissor.studies.executors import (
    MAX_BATCH,
    WORKER_DEATHS,
    _requeue,
    next_batch,
)

LIFT = object()  # stands for a lift description: batches compare lifts by identity


def tasks_of(count, base=LIFT, task=None):
    task = task if task is not None else {"kind": "sweep"}
    return {f"k{i:03d}": (base, {"i": i}, dict(task)) for i in range(count)}


def drain(queue, tasks, workers=2, **options):
    batches = []
    while queue:
        batches.append(next_batch(queue, tasks, workers, **options))
    return batches


def test_batches_group_equal_tasks_and_cover_every_key_once():
    tasks = tasks_of(200)  # a fresh but equal task dict per design, as a study builds
    batches = drain(list(tasks), tasks)
    assert [k for batch in batches for k in batch] == list(tasks)
    assert max(len(b) for b in batches) == MAX_BATCH
    assert len(batches[-1]) == 1  # the tail is split finely so no worker idles


def test_batches_never_mix_lifts_or_tasks():
    first, second = object(), object()
    tasks = {**tasks_of(40, first), **{f"m{i}": (second, {"i": i}, {"kind": "sweep"})
                                       for i in range(40)}}
    tasks.update({f"t{i}": (first, {"i": i}, {"kind": "tune"}) for i in range(40)})
    for batch in drain(list(tasks), tasks, workers=1):
        bases = {id(tasks[k][0]) for k in batch}
        kinds = {tasks[k][2]["kind"] for k in batch}
        assert len(bases) == 1 and len(kinds) == 1


def test_a_dead_batch_runs_again_alone_and_no_one_is_charged():
    tasks = tasks_of(64)
    queue, deaths, alone = list(tasks), {}, set()
    batch = next_batch(queue, tasks, 2, alone=alone)
    assert len(batch) > 1
    assert list(_requeue(batch, deaths, queue, alone)) == []
    assert deaths == {} and alone == set(batch)
    assert queue[:len(batch)] == batch  # back at the front, in order
    assert [next_batch(queue, tasks, 2, alone=alone) for _ in batch] == [[k] for k in batch]


def test_a_design_that_kills_its_worker_alone_is_recorded_failed_after_the_limit():
    queue, deaths, alone = [], {}, {"k000"}
    for attempt in range(1, WORKER_DEATHS + 1):
        rows = list(_requeue(["k000"], deaths, queue, alone))
        if attempt < WORKER_DEATHS:
            assert rows == [] and queue == ["k000"]
            queue.clear()
        else:
            assert [key for key, _ in rows] == ["k000"]
            assert "died 3 times" in rows[0][1]["status"] and queue == []
    assert deaths == {"k000": WORKER_DEATHS}
