"""vqmdp.store: checksummed zarr stores, damaged chunks, MDP round trips."""
from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from vqmdp import store
from vqmdp.mdp import SeparableGridMDP, SparseMDP
from vqmdp.mdp.stored import MDP_FIELDS, load_mdp, save_mdp
from vqmdp.tasks import puddle


def _arrays():
    rng = np.random.default_rng(0)
    return {
        "a": np.arange(1, 101, dtype=np.float64) * 1.5,
        "b": np.arange(12, dtype=np.int32).reshape(3, 4),
        "mask": rng.random(50) > 0.5,
        "u8": np.frombuffer(b"state-action map", dtype=np.uint8),
        "empty": np.zeros(0),
    }


def test_round_trip_arrays_and_attrs(tmp_path):
    path = tmp_path / "s.zarr"
    attrs = store.provenance(n=np.int64(10), theta=np.float64(1e-6), names=("a", "b"),
                             where=tmp_path, nested={"k": [1, 2]})
    store.write_store(path, _arrays(), attrs, chunks={"a": (10,)})
    arrays, got = store.read_store(path)
    assert sorted(arrays) == sorted(_arrays())
    for name, value in _arrays().items():
        assert_array_equal(arrays[name], value)
        assert arrays[name].dtype == value.dtype
        assert_array_equal(store.read_array(path, name), value)
    assert got["n"] == 10 and got["theta"] == 1e-6 and got["names"] == ["a", "b"]
    assert got["where"] == str(tmp_path) and got["nested"] == {"k": [1, 2]}
    assert got["vqmdp_version"] and got["created"]
    assert store.read_attrs(path) == got
    # written under a temporary name and renamed: nothing else is left beside it
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.zarr"]


def test_overwrite_replaces_store(tmp_path):
    path = tmp_path / "s.zarr"
    store.write_store(path, {"x": np.arange(5)})
    store.write_store(path, {"y": np.ones(3)}, {"v": 2})
    arrays, attrs = store.read_store(path)
    assert list(arrays) == ["y"] and attrs == {"v": 2}


def test_scalar_array_round_trip(tmp_path):
    path = tmp_path / "s.zarr"
    store.write_store(path, {"x": np.float64(3.5), "k": np.int64(7)})
    assert store.read_array(path, "x") == 3.5
    assert store.read_array(path, "k") == 7


def _flip_byte(chunk_file):
    data = bytearray(chunk_file.read_bytes())
    data[len(data) // 2] ^= 0xFF
    chunk_file.write_bytes(bytes(data))


def test_damaged_chunk_is_named(tmp_path):
    path = tmp_path / "s.zarr"
    store.write_store(path, _arrays(), chunks={"a": (10,)})
    chunk = path / "a" / "c" / "3"
    assert chunk.is_file()
    _flip_byte(chunk)
    with pytest.raises(store.StoreError) as info:
        store.read_array(path, "a")
    msg = str(info.value)
    assert str(path) in msg and "'a'" in msg and "chunk 3" in msg
    # other arrays still read
    assert_array_equal(store.read_array(path, "b"), _arrays()["b"])
    report = store.verify_store(path)
    damaged = [(name, key) for name, key, status in report if status != "ok"]
    assert damaged == [("a", "3")]
    assert [s for n, k, s in report if (n, k) == ("a", "3")][0].startswith("damaged")
    assert sorted(k for n, k, _ in report if n == "a") == sorted(str(i) for i in range(10))
    with pytest.raises(store.StoreError, match="chunk 3"):
        store.read_store(path)


def test_damaged_2d_chunk(tmp_path):
    path = tmp_path / "s.zarr"
    store.write_store(path, {"m": np.arange(1, 41.0).reshape(4, 10)}, chunks={"m": (2, 5)})
    _flip_byte(path / "m" / "c" / "1" / "0")
    with pytest.raises(store.StoreError, match=r"array 'm', chunk 1\.0"):
        store.read_array(path, "m")
    report = {(n, k): s for n, k, s in store.verify_store(path)}
    assert set(report) == {("m", "0.0"), ("m", "0.1"), ("m", "1.0"), ("m", "1.1")}
    assert [k for (_, k), s in report.items() if s != "ok"] == ["1.0"]


def test_missing_things(tmp_path):
    with pytest.raises(store.StoreError, match="no such store"):
        store.read_store(tmp_path / "nope.zarr")
    path = store.write_store(tmp_path / "s.zarr", {"x": np.arange(3)})
    with pytest.raises(store.StoreError, match="no array 'y'"):
        store.read_array(path, "y")
    with pytest.raises(store.StoreError, match="not an MDP"):
        load_mdp(path)


def _assert_same_fields(a, b, fields):
    for f in fields:
        x, y = getattr(a, f), getattr(b, f)
        if x is None:
            assert y is None, f
            continue
        assert x.dtype == y.dtype, f
        assert_array_equal(x, y, err_msg=f)


def test_mdp_round_trip_separable(tmp_path, model10):
    path = save_mdp(tmp_path / "m.zarr", model10, {"n": 10})
    back = load_mdp(path)
    assert isinstance(back, SeparableGridMDP) and back.shape == (10, 10)
    _assert_same_fields(model10, back, MDP_FIELDS["SeparableGridMDP"])
    attrs = store.read_attrs(path)
    assert attrs["kind"] == "SeparableGridMDP" and attrs["n"] == 10
    # and it is the same MDP: identical materialised rows
    a, b = model10.to_sparse(), back.to_sparse()
    _assert_same_fields(a, b, ("indptr", "succ", "prob"))


def test_mdp_round_trip_sparse(tmp_path):
    mdp = puddle.build_mdp(10, renormalise=False)
    back = load_mdp(save_mdp(tmp_path / "s.zarr", mdp))
    assert isinstance(back, SparseMDP)
    assert (back.n_states, back.n_actions) == (100, 4)
    _assert_same_fields(mdp, back, MDP_FIELDS["SparseMDP"])


def test_mdp_round_trip_hand_made(tmp_path):
    mdp = SparseMDP(3, 1, [0, 1, 1, 1], [1], [1.0], [[-1.0], [0.0], [0.0]],
                    [False, True, True], [0.0, 2.0, -3.0])
    back = load_mdp(save_mdp(tmp_path / "h.zarr", mdp))
    assert back.dropped is None
    _assert_same_fields(mdp, back, MDP_FIELDS["SparseMDP"])
