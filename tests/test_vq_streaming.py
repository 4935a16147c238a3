"""vqmdp.vq.streaming: Lloyd out of core equals the in-memory ``lloyd`` bit for bit, and a run
cut anywhere resumes to the same result."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from vqmdp.checkpoint import Checkpoint
from vqmdp.vq.lloyd import lloyd
from vqmdp.vq.streaming import (ArraySource, StreamingLloyd, accumulator_dtype)


def table(seed, n_vectors=48, n_elements=9, n_actions=6, high=7):
    """Integer distortions with a zero at each state's 'map action' and ties aplenty."""
    rng = np.random.default_rng(seed)
    d = rng.integers(0, high, (n_vectors, n_elements, n_actions))
    policy = rng.integers(0, n_actions, (n_vectors, n_elements))
    np.put_along_axis(d, policy[..., None], 0, axis=2)
    d[rng.random((n_vectors, n_elements)) < 0.1] = 0          # zero-distortion states
    return d.astype(np.int32)


class Recorder:
    def __init__(self):
        self.maps = {}

    def __call__(self, kind, iteration, assignment, codebook, total):
        self.maps[(iteration, kind)] = (assignment.copy(), codebook.copy(), total)


def assert_same(result, reference):
    assert_array_equal(result.clustering.assignment, reference.clustering.assignment)
    assert_array_equal(result.clustering.codebook, reference.clustering.codebook)
    assert result.clustering.total == reference.clustering.total
    assert_array_equal(result.history, reference.history)
    assert result.iterations == reference.iterations


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("group_size", [1, 5, 64])
def test_equals_in_memory_lloyd_bitwise(seed, group_size):
    d = table(seed)
    rng = np.random.default_rng(100 + seed)
    start = rng.integers(0, d.shape[2], (8, d.shape[1]))
    want = lloyd(d.astype(np.float64), start)
    got = StreamingLloyd(ArraySource(d, group_size), 8, codebook=start).run()
    assert_same(got, want)


def test_empty_clusters_are_filled_as_in_memory():
    """A doubled codebook leaves every copy empty: the empty-cluster rule moves vectors and
    their distortions between accumulators; the result is still lloyd's."""
    d = table(7, n_vectors=40)
    base = lloyd(d.astype(np.float64), d[:1].argmin(axis=2)).clustering.codebook
    start = np.concatenate([base] * 4)
    want = lloyd(d.astype(np.float64), start)
    got = StreamingLloyd(ArraySource(d, 3), 4, codebook=start).run()
    assert_same(got, want)
    assert len(set(got.clustering.assignment.tolist())) == 4


def test_half_step_maps_and_totals():
    d = table(3)
    start = np.random.default_rng(0).integers(0, d.shape[2], (6, d.shape[1]))
    rec = Recorder()
    res = StreamingLloyd(ArraySource(d, 4), 6, codebook=start, on_half_step=rec).run()
    for it in range(1, res.iterations + 1):
        for kind, col in (("composition", 0), ("computation", 1)):
            assignment, codebook, total = rec.maps[(it, kind)]
            # the total is the map's distortion: each vector's cost under its codeword
            cost = sum(int(d[v, np.arange(d.shape[1]), codebook[assignment[v]]].sum())
                       for v in range(d.shape[0]))
            assert cost == total == res.history[it - 1, col]


def test_a_partition_start_computes_first():
    d = table(5)
    labels = np.arange(d.shape[0]) * 5 // d.shape[0]
    T = np.stack([d[labels == c].sum(axis=0) for c in range(5)])
    want = lloyd(d.astype(np.float64), T.argmin(axis=2))
    got = StreamingLloyd(ArraySource(d, 7), 5, assignment=labels).run()
    assert np.isnan(got.history[0, 0]) and got.history[0, 1] == T.min(axis=2).sum()
    assert_array_equal(got.clustering.codebook, want.clustering.codebook)
    assert_array_equal(got.clustering.assignment, want.clustering.assignment)
    assert_array_equal(got.history[1:], want.history)


class Killed(Exception):
    pass


class Dying(ArraySource):
    """Dies at its ``calls``-th request for a group."""

    def __init__(self, d, group_size, calls):
        super().__init__(d, group_size)
        self.calls = calls

    def distortions(self, group):
        self.calls -= 1
        if self.calls < 0:
            raise Killed
        return super().distortions(group)


# three kill points (and random kills after each) by default; a second table under slow
@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=pytest.mark.slow)])
def test_killed_anywhere_resumes_bitwise(tmp_path, seed):
    d = table(seed + 20)
    start = np.random.default_rng(seed).integers(0, d.shape[2], (6, d.shape[1]))
    want_rec = Recorder()
    want = StreamingLloyd(ArraySource(d, 5), 6, codebook=start, on_half_step=want_rec).run()
    total_calls = want.iterations * ArraySource(d, 5).n_groups
    rng = np.random.default_rng(seed)
    for k, kill_at in enumerate(sorted(rng.choice(total_calls, 3, replace=False))):
        out = tmp_path / f"run{k}" / "lloyd"
        out.parent.mkdir()
        rec, kills = Recorder(), 0
        left = int(kill_at)
        while True:
            ck = Checkpoint(out, "fp", every_seconds=0.0)
            try:
                got = StreamingLloyd(Dying(d, 5, left), 6, codebook=start, checkpoint=ck,
                                     on_half_step=rec).run()
                break
            except Killed:
                kills += 1
                left = int(rng.integers(1, 12))
        assert kills >= 1
        assert_same(got, want)
        assert rec.maps.keys() == want_rec.maps.keys()
        for key, (a, c, t) in want_rec.maps.items():
            assert_array_equal(rec.maps[key][0], a)
            assert_array_equal(rec.maps[key][1], c)
            assert rec.maps[key][2] == t
        # a finished run asked again returns at once, without a pass
        again = StreamingLloyd(Dying(d, 5, 0), 6, codebook=start,
                               checkpoint=Checkpoint(out, "fp", every_seconds=0.0)).run()
        assert_same(again, want)


def test_accumulator_dtype_and_checks():
    small = ArraySource(np.full((10, 2, 3), 65535, np.int32))
    assert accumulator_dtype(small) is np.int32
    big = ArraySource(np.zeros((40000, 1, 2), np.int32))
    big.bound = 65535
    assert accumulator_dtype(big) is np.int64
    with pytest.raises(ValueError, match="integer"):
        ArraySource(np.full((2, 2, 2), 0.5))
    with pytest.raises(ValueError, match="not both"):
        StreamingLloyd(small, 2)
    with pytest.raises(ValueError, match="outside"):
        StreamingLloyd(small, 2, codebook=np.full((2, 2), 3))
