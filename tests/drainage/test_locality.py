"""The Morton renumbering of drainage: the curve's order, and results bit for bit those without it."""

from __future__ import annotations

import numpy as np
import pytest

from poregas.drainage import drain, quasistatic
from poregas.drainage.locality import MORTON_BITS, morton_order
from poregas.network import extract_network
from poregas.packing import generate_packing


def _naive_code(q: np.ndarray) -> int:
    """Morton code of integer coordinates q (d,), bit by bit: bit b of axis a goes to d * b + a."""
    return sum(
        ((int(v) >> b) & 1) << (len(q) * b + a)
        for b in range(MORTON_BITS[len(q)])
        for a, v in enumerate(q)
    )


@pytest.mark.parametrize("dim", [2, 3])
def test_morton_order_interleaves_the_bits_of_the_grid_coordinates(dim, seed):
    top = (1 << MORTON_BITS[dim]) - 1
    q = np.random.default_rng(seed(1)).integers(0, top + 1, (400, dim))
    # the corners fix the bounding box, so the scaling keeps the integers
    q[0], q[1] = 0, top
    codes = np.array([_naive_code(v) for v in q], dtype=np.uint64)
    np.testing.assert_array_equal(
        morton_order(q.astype(float)), np.argsort(codes, kind="stable")
    )


def test_morton_order_is_a_permutation_and_refuses_bad_points():
    ties = morton_order(np.zeros((5, 3)))  # ties keep their index order
    assert ties.tolist() == [0, 1, 2, 3, 4]
    assert morton_order(np.zeros((0, 3))).size == 0
    with pytest.raises(ValueError, match="shape"):
        morton_order(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="finite"):
        morton_order(np.array([[0.0, np.nan, 1.0]]))


def _arrays(res) -> dict[str, np.ndarray]:
    out = {
        k: np.asarray(getattr(res, k))
        for k in (
            "drain_step",
            "connected_until",
            "invasion_curvature",
            "trapped",
            "sources",
        )
    }
    out.update({f"curve_{k}": np.asarray(v) for k, v in res.curve.items()})
    for k in (
        "threshold_curvature",
        "wrap_curvature",
        "sw_irreducible_pores",
        "sw_irreducible_with_rings",
        "throats_invaded_at_threshold",
    ):
        out[k] = np.asarray(getattr(res, k))
    return out


@pytest.fixture(scope="module")
def networks():
    pack = generate_packing(200, distribution="lognormal", std=0.3, seed=3)
    return {
        False: extract_network(pack),
        True: extract_network(pack, sub_box=(1, 7, 1, 7, 1, 7)),
    }


@pytest.mark.parametrize("rings", [True, False])
@pytest.mark.parametrize("finite", [False, True])
def test_renumbered_passes_give_the_same_bits_as_the_network_order(
    networks, monkeypatch, rings, finite
):
    net = networks[finite]
    perm = morton_order(net.pore_coords)
    # the renumbering does move pores
    assert not np.array_equal(perm, np.arange(net.n_pores))
    kw = {"rings": rings} if finite else {"rings": rings, "sources": 5, "seed": 2}
    renumbered = _arrays(drain(net, **kw))
    monkeypatch.setattr(quasistatic, "morton_order", lambda x: np.arange(len(x)))
    plain = _arrays(drain(net, **kw))
    assert renumbered.keys() == plain.keys()
    for k in plain:
        assert renumbered[k].tobytes() == plain[k].tobytes(), k
