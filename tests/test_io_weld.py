"""Welding repeated positions (STL's corners): io/_weld.py and its numpy twin, by hand."""

import numpy as np
import pytest

from termshade import kernels
from termshade.io._weld import _weld_kernel, weld
from termshade.plain import weld as plain_weld


@pytest.fixture(params=["numba", "plain"])
def kernel(request):
    with kernels.forced(request.param):
        yield request.param


def test_weld_by_hand(kernel):
    v = np.array(
        [
            [1.0, 2.0, 3.0],  # 0 -> 0
            [0.0, 0.0, 0.0],  # 1 -> 1
            [1.0, 2.0, 3.0],  # 2 -> 0
            [-0.0, 0.0, -0.0],  # 3 -> 1: -0.0 is 0.0
            [1.0, 2.0, 3.0000000000000004],  # 4 -> 2: one ulp away is another position
            [0.0, 0.0, 0.0],  # 5 -> 1
        ]
    )
    unique, index = weld(v)
    assert index.tolist() == [0, 1, 0, 1, 2, 1]
    assert unique.tolist() == [[1, 2, 3], [0, 0, 0], [1, 2, 3.0000000000000004]]
    assert np.array_equal(unique[index], v)
    assert not np.signbit(unique).any()
    for rows in (v[:1], v[:2], v[[0, 2]]):  # one row (its transpose is a view), two
        unique, index = weld(rows)
        assert np.array_equal(unique[index], rows) and len(unique) == len(np.unique(rows, axis=0))


def test_weld_keeps_the_order_of_first_occurrence_on_random_soups(kernel):
    rng = np.random.default_rng(5)
    points = rng.normal(size=(50, 3))
    pick = rng.integers(0, 50, 400)
    unique, index = weld(points[pick])
    assert np.array_equal(unique[index], points[pick])
    _, first = np.unique(pick, return_index=True)
    assert np.array_equal(unique, points[pick[np.sort(first)]])
    assert len(unique) == len(set(pick.tolist()))


def test_the_kernel_and_its_twin_agree_row_for_row():
    rng = np.random.default_rng(7)
    grid = rng.integers(-3, 4, size=(5000, 3)).astype(np.float64) / 2  # many repeats
    bits = np.ascontiguousarray(grid + 0.0).view(np.uint64)
    out = []
    for fn in (_weld_kernel, plain_weld.weld_kernel):
        index, first = np.empty(len(bits), np.int64), np.empty(len(bits), np.int64)
        m = fn(bits, index, first)
        out.append((m, index, first[:m]))
    (m0, i0, f0), (m1, i1, f1) = out
    assert m0 == m1 == len(np.unique(grid, axis=0))
    assert np.array_equal(i0, i1) and np.array_equal(f0, f1)


def test_the_twin_is_exact_when_keys_collide(monkeypatch):
    # a key that puts every position in one of two runs: the coordinates decide
    rng = np.random.default_rng(6)
    points = rng.normal(size=(30, 3))
    soup = points[rng.integers(0, 30, 200)]
    with kernels.forced("plain"):
        want = weld(soup)
        monkeypatch.setattr(plain_weld, "position_key", lambda bits: bits[:, 0] & np.uint64(1))
        got = weld(soup)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


def test_weld_of_nothing_and_keys_of_equal_positions():
    unique, index = weld(np.zeros((0, 3)))
    assert unique.shape == (0, 3) and index.shape == (0,)
    bits = np.array([[1.5, -2.0, 7.0], [1.5, -2.0, 7.0], [7.0, -2.0, 1.5]]).view(np.uint64)
    key = plain_weld.position_key(bits)
    assert key[0] == key[1] != key[2]  # the coordinates' order counts


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_a_line_of_points_spreads_over_the_table(axis):
    # points along one axis (0, 0, z) differ in a few bits of one coordinate: their
    # keys' top bits, the kernel's slots, must still be nearly all different (with
    # products and shifts alone, a line along z used a quarter of the slots and the
    # probing went quadratic: 80k points took 2.6 s)
    n = 1 << 15
    points = np.zeros((n, 3))
    points[:, axis] = np.arange(n)
    slots = plain_weld.position_key(points.view(np.uint64)) >> np.uint64(64 - 17)
    assert len(np.unique(slots)) > 0.75 * n  # a random key fills 1 - e^(-1/4) = 88 %
