"""An independent line-of-sight check (the rule of astar_study/kernels/theta.py): it
clips the segment against every obstacle square of its bounding box in exact integer
arithmetic, and finds the corner points it passes by divisibility, instead of walking
cells as the kernel does. Shared by tests/test_theta.py and tests/test_smoothing.py."""

from __future__ import annotations

import math

import numpy as np


def _clip_hits(grid, a, b, closed):
    """Obstacle cells whose square (open, or closed if ``closed``) the segment a-b meets.

    In doubled coordinates the segment is 2a + t * 2d, t in [0, 1], and the square of
    cell (R, C) is (2R - 1, 2R + 1) x (2C - 1, 2C + 1). Per axis the square gives a
    t-interval (lo / den, hi / den) with den > 0; the segment meets the square when every
    lower bound (those and 0) is below every upper bound (those and 1), compared by
    cross-multiplication of integers.
    """
    (r0, c0), (r1, c1) = a, b
    rlo, rhi = min(r0, r1), max(r0, r1)
    clo, chi = min(c0, c1), max(c0, c1)
    rs, cs = np.nonzero(grid[rlo : rhi + 1, clo : chi + 1])
    R = rs.astype(np.int64) + rlo
    C = cs.astype(np.int64) + clo
    ok = np.ones(len(R), bool)
    bounds = []  # (lo, hi, den) per axis that moves
    for P, p0, d in ((R, r0, r1 - r0), (C, c0, c1 - c0)):
        if d == 0:  # the axis stays at p0: inside the open strip only if P == p0
            ok &= (np.abs(P - p0) <= 1) if closed else (P == p0)
            continue
        s = 1 if d > 0 else -1
        lo = s * (2 * P - 2 * p0) - 1
        hi = s * (2 * P - 2 * p0) + 1
        bounds.append((lo, hi, 2 * abs(d)))
    less = np.less_equal if closed else np.less
    for lo, hi, den in bounds:
        ok &= less(lo, den)  # lo / den < 1
        ok &= less(0, hi)  # 0 < hi / den
    if len(bounds) == 2:
        (lo1, hi1, d1), (lo2, hi2, d2) = bounds
        ok &= less(lo1 * d2, hi2 * d1)
        ok &= less(lo2 * d1, hi1 * d2)
    return list(zip(R[ok].tolist(), C[ok].tolist()))


def _corner_sides(a, b):
    """For each grid corner the segment passes exactly through, its two side cells."""
    (r0, c0), (r1, c1) = a, b
    dr, dc = r1 - r0, c1 - c0
    if dr == 0 or dc == 0:
        return []
    sr, sc = (1 if dr > 0 else -1), (1 if dc > 0 else -1)
    out = []
    for k in range(abs(dr)):
        # The k-th row boundary: doubled row 2 r0 + sr (2k + 1), at t = (2k + 1) / (2|dr|).
        num = (2 * k + 1) * dc
        if num % abs(dr):
            continue
        col2 = 2 * c0 + num // abs(dr)  # doubled column at that t
        if col2 % 2 == 0:
            continue  # a cell centre's column: the crossing is in an edge's middle
        row2 = 2 * r0 + sr * (2 * k + 1)
        out.append((((row2 - sr) // 2, (col2 + sc) // 2), ((row2 + sr) // 2, (col2 - sc) // 2)))
    return out


def visible(grid, a, b, corner):
    """The documented line-of-sight rule, computed independently of the kernel."""
    if _clip_hits(grid, a, b, closed=False):
        return False
    for s1, s2 in _corner_sides(a, b):
        x, y = bool(grid[s1]), bool(grid[s2])
        if corner == "never" and (x or y):
            return False
        if corner == "if_one_free" and x and y:
            return False
    if corner == "never":
        # With no corner cutting the rule is: the segment touches no obstacle at all.
        assert not _clip_hits(grid, a, b, closed=True), (a, b)
    return True


def dense_sample_hits(grid, a, b, per_unit=64):
    """A crude third opinion: does a sampled point of the segment lie inside an obstacle?

    Points on a cell boundary (within 1e-9) are not inside any cell and are skipped.
    """
    (r0, c0), (r1, c1) = a, b
    n = max(2, int(per_unit * math.hypot(r1 - r0, c1 - c0)))
    t = (np.arange(n) + 0.5) / n
    rr = r0 + t * (r1 - r0)
    cc = c0 + t * (c1 - c0)
    # x - round(x) lies in [-0.5, 0.5]; +-0.5 is a cell boundary.
    inside = (np.abs(np.abs(rr - np.round(rr)) - 0.5) > 1e-9) & (
        np.abs(np.abs(cc - np.round(cc)) - 0.5) > 1e-9
    )
    ri, ci = np.round(rr[inside]).astype(int), np.round(cc[inside]).astype(int)
    return bool(grid[ri, ci].any())
