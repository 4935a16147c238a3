import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from vqmdp.vq.blocking import Blocking
from vqmdp.vq.entropy import (action_entropy, compression_ratio_limit, element_entropies,
                              mean_entropy, normalised_entropy)
from vqmdp.vq.vqmap import VQMap


def test_entropy_of_sets_of_actions():
    assert action_entropy([2, 2, 2], 4) == 0.0
    assert action_entropy([0, 1, 2, 3], 4) == pytest.approx(2.0)  # log2 M, the maximum
    assert action_entropy([0, 0, 0, 1], 4) == pytest.approx(-(0.75 * math.log2(0.75) + 0.25 * math.log2(0.25)))


def test_fig_4_9_rows_alike_beat_columns():
    """Fig. 4.9's point: tiles whose rows are alike have zero entropy cut horizontally."""
    tiles = np.tile(np.array([0, 1, 2, 3, 0, 1]), (6, 1))  # every row the same
    horizontal = Blocking((6, 6), (1, 6))
    vertical = Blocking((6, 6), (6, 1))
    assert mean_entropy(tiles.ravel(), horizontal, 4) == 0.0
    by_hand = action_entropy([0, 1, 2, 3, 0, 1], 4)  # each column holds a whole row's mix
    assert mean_entropy(tiles.ravel(), vertical, 4) == pytest.approx(by_hand)
    assert normalised_entropy(tiles.ravel(), vertical, 4) == pytest.approx(by_hand / math.log2(6))


def test_element_entropies_match_a_direct_count():
    rng = np.random.default_rng(5)
    policy = rng.integers(0, 3, 12 * 8)
    b = Blocking((12, 8), (3, 2))
    vectors = b.vectors(policy)
    expected = [action_entropy(vectors[:, e], 3) for e in range(b.n_elements)]
    assert_allclose(element_entropies(policy, b, 3), expected)
    assert math.isnan(normalised_entropy(policy, Blocking((12, 8), (12, 8)), 3))


@pytest.mark.parametrize("n, widths, n_codewords", [(100, (1, 100), 10), (400, (1, 400), 16),
                                                     (40, (4, 5), 7), (10, (10, 10), 1)])
def test_compression_ratio_limit_is_eq_3_18_over_eq_2_2(n, widths, n_codewords):
    b = Blocking((n, n), widths)
    vq = VQMap(np.zeros(b.n_vectors, int), np.zeros((n_codewords, b.n_elements), int), b, 4)
    assert compression_ratio_limit(n * n, b.n_elements, n_codewords, 4) == \
        pytest.approx(vq.size_bits / (2 * n * n))
