"""Stores of every kind the workflow writes: a flipped byte is an error naming the store, the
array and the chunk; `vqmdp inspect --verify` reports it. Bit packing by property tests."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_array_equal

from vqmdp import store
from vqmdp.cli import main as cli
from vqmdp.experiments import puddle as exp
from vqmdp.experiments import puddle_vq
from vqmdp.samap import StateActionMap, bits_per_action, pack_indices, unpack_indices


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    d = tmp_path_factory.mktemp("stores")
    exp.transitions(10, d / "mdp.zarr", eta=1e-7, renormalise=True, reward_points_per_axis=2)
    exp.value_iterate(d / "mdp.zarr", d / "vi.zarr", theta=1e-6, max_sweeps=1000,
                      order="ascending")
    puddle_vq.distortions(d / "mdp.zarr", d / "vi.zarr", d / "distortion.zarr",
                          "state_value", 10, 1)
    puddle_vq.cluster(d / "distortion.zarr", d / "vqmaps.zarr", [2, 4], 50)
    return d


KINDS = {"mdp.zarr": "kx_weights", "vi.zarr": "V", "distortion.zarr": "distortion",
         "vqmaps.zarr": "codebook_4"}


def _flip_first_chunk(array_dir):
    chunk = sorted(p for p in (array_dir / "c").rglob("*") if p.is_file())[0]
    data = bytearray(chunk.read_bytes())
    data[len(data) // 2] ^= 0x10
    chunk.write_bytes(bytes(data))
    return chunk


@pytest.mark.parametrize("kind, array", KINDS.items())
def test_a_flipped_byte_names_store_array_and_chunk(stores, tmp_path, kind, array, capsys):
    import shutil

    copy = tmp_path / kind
    shutil.copytree(stores / kind, copy)
    assert store.verify_store(copy) and all(s == "ok" for *_, s in store.verify_store(copy))
    assert cli(["inspect", str(copy), "--verify"]) == 0
    chunk = _flip_first_chunk(copy / array)
    key = ".".join(chunk.relative_to(copy / array / "c").parts)
    with pytest.raises(store.StoreError) as err:
        store.read_array(copy, array)
    message = str(err.value)
    assert str(copy) in message and repr(array) in message and f"chunk {key}" in message
    capsys.readouterr()
    assert cli(["inspect", str(copy), "--verify"]) == 1
    out = capsys.readouterr().out
    assert f"{array} chunk {key}: damaged" in out


def test_inspect_shows_provenance(stores, capsys):
    assert cli(["inspect", str(stores / "vi.zarr")]) == 0
    out = capsys.readouterr().out
    assert "kind: value_iteration" in out and "task: puddle" in out and "n: 10" in out
    assert "size_bits: 200" in out and "vqmdp_version" in out
    assert cli(["inspect", str(stores / "nothing.zarr")]) == 2


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 300).flatmap(
    lambda m: st.tuples(st.just(m), st.lists(st.integers(0, m - 1), min_size=0, max_size=200))))
def test_pack_unpack_round_trip(case):
    n_actions, actions = case
    bits = bits_per_action(n_actions)
    data = pack_indices(np.array(actions, dtype=np.int64), bits)
    assert len(data) == (len(actions) * bits + 7) // 8
    assert_array_equal(unpack_indices(data, len(actions), bits), actions)
    if actions:
        m = StateActionMap(actions, n_actions)
        assert m.size_bits == bits * len(actions)
        assert StateActionMap.frombytes(m.tobytes(), len(actions), n_actions).tobytes() == m.tobytes()
        assert m.to_bitstring() == "".join(format(a, f"0{bits}b") if bits else "" for a in actions)
