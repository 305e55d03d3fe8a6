"""The ordering colony's local search against brute force on small random matrices.

Every neighbourhood :func:`antpath._kernels.local_search` runs is checked by enumerating its
moves in plain Python: with full candidate lists the tour it returns must be a local optimum
of each (no move of the brute force improves it), a permutation, never dearer than the tour
it was given, and its returned cost the recomputed one.
"""

from __future__ import annotations

from dataclasses import replace
from itertools import combinations

import numpy as np
import pytest

from antpath import CostModel, Space, VoxelGrid, _kernels
from antpath.errors import InvalidParameterError
from antpath.tour import TOUR_PRESETS, TourColony, leg_matrix
from antpath.tour.colony import candidate_lists, symmetric_equivalent, without_potential
from antpath.tour.heldkarp import held_karp

#: a move of the brute force must gain more than this to count (the kernel's own tolerance
#: is relative and far smaller, so a move it missed shows)
TOL = 1e-7


def cost(d, t) -> float:
    return float(sum(d[t[i], t[(i + 1) % len(t)]] for i in range(len(t))))


def exchanges(t):
    """Every pure 3-opt move without reversal: segments A B C -> A C B."""
    n = len(t)
    for i, j, k in combinations(range(n), 3):
        yield t[:i + 1] + t[j + 1:k + 1] + t[i + 1:j + 1] + t[k + 1:]


def or_moves(t, max_segment):
    """Every move of a segment of 1..max_segment cities, as it is and reversed."""
    n = len(t)
    for length in range(1, max_segment + 1):
        if length + 3 > n:
            break
        for p in range(n):
            seg = [t[(p + s) % n] for s in range(length)]
            rest = [t[(p + length + s) % n] for s in range(n - length)]
            for at in range(1, len(rest)):
                for piece in (seg, seg[::-1]):
                    yield rest[:at] + piece + rest[at:]


def two_opt_moves(t):
    n = len(t)
    for i, j in combinations(range(n), 2):
        yield t[:i] + t[i:j + 1][::-1] + t[j + 1:]


def best_gain(d, t, moves) -> float:
    c = cost(d, t)
    return max((c - cost(d, m) for m in moves), default=0.0)


def random_matrix(rng, n, symmetric):
    """Shortest-path costs over random arc weights: metric, as leg matrices are (Or-opt
    prunes segments whose removal gains nothing, which only loses moves when the triangle
    inequality fails)."""
    d = rng.uniform(1.0, 100.0, (n, n))
    if symmetric:
        d = (d + d.T) / 2
    np.fill_diagonal(d, 0.0)
    for k in range(n):
        d = np.minimum(d, d[:, k:k + 1] + d[k:k + 1, :])
    return d


def lists(d, size):
    """The candidate lists the colony gives the kernels: from and to each city."""
    if np.array_equal(d, d.T):
        nn = candidate_lists(d, size)
        return nn, nn
    return candidate_lists(d, size, by="from"), candidate_lists(d, size, by="to")


def improve(d, tour, *, exchange=True, max_segment=3, size=None):
    n = len(d)
    t = np.array(tour, np.int64)
    work = np.empty(n, np.int64), np.zeros(n, np.uint8), np.empty(n, np.int64)
    c = _kernels.local_search(d, *lists(d, size or n - 1), t, *work,
                              bool(np.array_equal(d, d.T)), max_segment, exchange)
    return t, c


@pytest.mark.parametrize("symmetric", [False, True])
def test_the_local_search_ends_at_a_brute_force_local_optimum(symmetric):
    rng = np.random.default_rng(20)
    for _ in range(60):
        n = int(rng.integers(5, 11))
        d = random_matrix(rng, n, symmetric)
        start = rng.permutation(n).tolist()
        t, c = improve(d, start)
        tl = t.tolist()
        assert sorted(tl) == list(range(n))
        assert c == pytest.approx(cost(d, tl), abs=1e-9)
        assert c <= cost(d, start) + 1e-9
        assert best_gain(d, tl, exchanges(tl)) <= TOL
        assert best_gain(d, tl, or_moves(tl, 3)) <= TOL
        if symmetric:
            assert best_gain(d, tl, two_opt_moves(tl)) <= TOL


def test_or_opt_alone_leaves_exchanges_the_segment_exchange_finds():
    """Without the exchange some Or-opt optima still have an improving exchange (so the
    brute force above can tell the two apart), and with it none has."""
    rng = np.random.default_rng(3)
    left = 0
    for _ in range(40):
        n = 10
        d = random_matrix(rng, n, False)
        start = rng.permutation(n).tolist()
        t, _ = improve(d, start, exchange=False, max_segment=1)
        left += best_gain(d, t.tolist(), exchanges(t.tolist())) > TOL
        t, _ = improve(d, start, exchange=True, max_segment=1)
        assert best_gain(d, t.tolist(), exchanges(t.tolist())) <= TOL
    assert left > 0


def test_the_local_search_with_short_candidate_lists_never_worsens_a_tour():
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = int(rng.integers(12, 60))
        d = random_matrix(rng, n, bool(rng.integers(2)))
        start = rng.permutation(n)
        t, c = improve(d, start, size=5)
        assert sorted(t.tolist()) == list(range(n))
        assert c == pytest.approx(cost(d, t.tolist()), abs=1e-9)
        assert c <= cost(d, start.tolist()) + 1e-9


@pytest.mark.parametrize("improve_on", ["every_ant", "iteration_best"])
def test_both_local_search_schedules_are_reproducible_and_meet_held_karp(improve_on):
    rng = np.random.default_rng(8)
    d = random_matrix(rng, 13, False)
    _, opt = held_karp(d)
    col = replace(TOUR_PRESETS["mmas"], improve=improve_on).with_stop(iterations=150,
                                                                     patience=60)
    runs = [replace(col, workers=w).solve(d, seed=4) for w in (1, 2, 1)]
    for r in runs[1:]:
        assert np.array_equal(r.sequence, runs[0].sequence)
        assert r.cost == runs[0].cost
        assert np.array_equal(r.history["best_cost"], runs[0].history["best_cost"])
    if improve_on == "every_ant":
        assert runs[0].cost == pytest.approx(opt, rel=1e-12)
    else:  # one local search per iteration: cheaper, and here not always optimal
        assert opt * (1 - 1e-12) <= runs[0].cost <= opt * 1.02


def test_the_colony_refuses_an_unknown_local_search_schedule():
    with pytest.raises(InvalidParameterError, match="improve"):
        TourColony(improve="everyone").solve(np.ones((6, 6)) - np.eye(6), seed=0)


def climb_legs(seed, n, climb_weight=1.5):
    """The exact leg matrix (A* for every pair) of ``n`` random free cells of a small
    random map with the climb weight: asymmetric."""
    rng = np.random.default_rng(seed)
    occ = rng.random((9, 8, 5)) < 0.15
    free = np.argwhere(~occ)
    cells = free[rng.choice(len(free), n, replace=False)]
    space = Space(VoxelGrid(occ), cost=CostModel(climb_weight=climb_weight))
    legs = leg_matrix(space, cells, [f"w{i}" for i in range(n)], workers=1, strategy="astar")
    return legs.costs, cells


def test_candidate_lists_from_and_to_a_city():
    d = np.array([[0, 1, 9, 5], [8, 0, 2, 7], [3, 6, 0, 4], [2, 9, 1, 0]], float)
    assert candidate_lists(d, 2, by="from").tolist() == [[1, 3], [2, 3], [0, 3], [2, 0]]
    assert candidate_lists(d, 2, by="to").tolist() == [[3, 2], [0, 2], [3, 1], [2, 0]]
    assert candidate_lists(d, 2).tolist() == [[3, 1], [2, 0], [3, 1], [2, 0]]


def test_taking_out_the_potential_keeps_every_closed_tour_s_cost():
    rng = np.random.default_rng(11)
    d = random_matrix(rng, 9, False)
    z = rng.uniform(0, 50, 9)
    tilted = d + d.T + (z[None, :] - z[:, None])  # symmetric plus a potential difference
    r = without_potential(tilted)
    assert np.allclose(r, r.T, atol=1e-9) and np.allclose(r, d + d.T, atol=1e-9)
    r = without_potential(d)
    for _ in range(10):
        t = rng.permutation(9).tolist()
        assert cost(r, t) == pytest.approx(cost(d, t), rel=1e-12)


def test_a_climb_leg_matrix_is_a_symmetric_tsp_in_disguise():
    d, cells = climb_legs(1, 12)
    finite = np.isfinite(d)
    if not finite.all():  # a walled-in cell: keep the part the first one reaches
        keep = finite[0]
        d, cells = d[np.ix_(keep, keep)], cells[keep]
    assert not np.array_equal(d, d.T)
    # W(a->b) - W(b->a) = k (z_b - z_a): the ascent is charged, the descent not
    assert np.allclose(d - d.T, 1.5 * (cells[None, :, 2] - cells[:, None, 2]), atol=1e-9)
    s = symmetric_equivalent(d)
    assert s is not None and np.array_equal(s, s.T)
    rng = np.random.default_rng(2)
    for _ in range(20):
        t = rng.permutation(len(d)).tolist()
        assert cost(s, t) == pytest.approx(cost(d, t), rel=1e-12)
    other = random_matrix(rng, 12, False)
    assert symmetric_equivalent(other) is None


def test_the_colony_orders_a_climb_matrix_as_its_symmetric_equivalent_and_meets_held_karp():
    d, _ = climb_legs(4, 14)
    assert np.isfinite(d).all()
    _, opt = held_karp(d)
    col = TOUR_PRESETS["mmas"].with_stop(iterations=200, patience=60)
    for symmetrise in (True, False):
        r = replace(col, symmetrise=symmetrise).solve(d, seed=3)
        assert r.stats["symmetrised"] is symmetrise and r.stats["symmetric"] is False
        assert r.cost == pytest.approx(cost(d, r.sequence.tolist()), rel=1e-12)
        assert r.cost == pytest.approx(opt, rel=1e-9)
