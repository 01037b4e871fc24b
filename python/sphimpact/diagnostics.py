"""Structural diagnostics of SPH particle data for beams (pure numpy).

SI units throughout. 2D fields are per metre of depth: volumes are areas (m^2), stresses are Pa;
section resultants are multiplied by the beam's out-of-plane width ``b`` (m) so they come out as
forces (N) and moments (N m) on the whole beam. A 3D beam bending in the x-y plane is handed to
``BeamSections`` as its x-y projection with volumes divided by b (the area per metre of width),
which gives the same sums; ``ReferenceGradient`` takes 2D and 3D particles.

The beam axis is +x in the reference configuration and its thickness runs along y. Particles sit
on a cell-centred lattice of spacing dx, so each lattice column (one reference x) is a cross-section.
"""
from __future__ import annotations

import numpy as np

from .kernels import kernel
from .neighbours import neighbour_pairs

# Determinant of the (dimensionless, ~identity) moment matrix below which the kernel-gradient
# correction is considered singular and the plain SPH gradient is used instead.
_DET_MIN = 1e-6


def _field(values, n: int, name: str) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.shape[:1] != (n,):
        raise ValueError(f"{name} must have one entry per particle ({n}), got shape {a.shape}")
    return a


class BeamSections:
    """Cross-sections of a 2D beam: the lattice columns whose reference x lies in [x_start, x_end].

    Attributes: ``centres`` (k,) reference x of each section (m); ``members`` list of index arrays
    into the particle arrays; ``count`` the number of sections k.
    """

    def __init__(self, reference_position, spacing: float, x_start: float, x_end: float):
        X = np.asarray(reference_position, dtype=float)
        if X.ndim != 2 or X.shape[1] != 2:
            raise ValueError(f"reference_position must have shape (n, 2), got {X.shape}")
        if not (np.isfinite(spacing) and spacing > 0):
            raise ValueError(f"spacing must be a finite value > 0 m, got {spacing!r}")
        self.n = X.shape[0]
        # A small tolerance so lattice x computed with round-off still counts as inside the range.
        tol = 1e-6 * spacing
        inside = np.nonzero((X[:, 0] >= x_start - tol) & (X[:, 0] <= x_end + tol))[0]
        if inside.size == 0:
            raise ValueError(f"no particle has reference x in [{x_start}, {x_end}] m")
        # Columns are found by gaps in sorted x rather than by rounding to a lattice origin, so the
        # caller need not know x0; lattice columns are dx apart, round-off is far below dx/2.
        order = inside[np.argsort(X[inside, 0], kind="stable")]
        breaks = np.nonzero(np.diff(X[order, 0]) > 0.5 * spacing)[0] + 1
        self.members = [np.sort(m) for m in np.split(order, breaks)]
        self.count = len(self.members)
        self.centres = np.array([X[m, 0].mean() for m in self.members])
        # Flattened (particle, section) pairs so every per-section sum is one bincount.
        self._index = np.concatenate(self.members)
        self._section = np.repeat(np.arange(self.count), [m.size for m in self.members])

    def _sum(self, weights) -> np.ndarray:
        return np.bincount(self._section, weights=weights, minlength=self.count)

    def _geometry(self, position, volume):
        """Per-section centroid c (k,2), unit tangent t (k,2), normal n (k,2) and axial width w (k,)."""
        if self.count < 2:
            raise ValueError("the axis direction needs at least two sections")
        x0, x1 = self._columns(_field(position, self.n, "position"))
        V = np.ones(self._index.size) if volume is None else _field(volume, self.n, "volume").take(self._index)
        Vk = self._sum(V)
        c = np.empty((self.count, 2))
        c[:, 0], c[:, 1] = self._sum(V * x0) / Vk, self._sum(V * x1) / Vk
        # Central differences inside, one-sided at the two ends (like np.gradient).
        d = np.empty_like(c)
        d[1:-1] = 0.5 * (c[2:] - c[:-2])
        d[0], d[-1] = c[1] - c[0], c[-1] - c[-2]
        w = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])
        if np.any(w <= 0):
            raise ValueError("two neighbouring section centroids coincide; the axis is undefined")
        t = d / w[:, None]
        n = np.empty_like(t)
        n[:, 0], n[:, 1] = -t[:, 1], t[:, 0]  # t rotated by +90 degrees
        return c, t, n, w

    def _columns(self, position):
        """x and y of the (particle, section) pairs, one contiguous array each (gathers by row are
        much cheaper than a fancy index of the (n, 2) array)."""
        return position[:, 0].take(self._index), position[:, 1].take(self._index)

    def resultants(self, position, volume, sxx, syy, sxy, width: float) -> dict:
        """Axial force N (N), shear force Q (N) and bending moment M (N m) of each section.

        ``position`` (n,2) current positions (m); ``volume`` (n,) current volumes (m^2 per metre
        depth); ``sxx, syy, sxy`` (n,) the full in-plane Cauchy stress (Pa); ``width`` b (m).

        Each particle is a strip of the section of height V_i / w_k, w_k being the column's width
        along the current axis, so sum V_i / w_k is the section depth. With eta the distance from
        the centroid along the normal n = t rotated +90 degrees:
        N = b sum sigma_tt V/w, Q = b sum sigma_tn V/w, M = -b sum sigma_tt eta V/w.
        Sign: M > 0 is sagging, the fibres on the +n side in compression (e.g. sigma_xx = -k E y,
        k > 0, gives M = +E k I). Returns also ``centroid`` (k,2) in m and ``tangent`` (k,2).
        """
        if not (np.isfinite(width) and width > 0):
            raise ValueError(f"width must be a finite value > 0 m, got {width!r}")
        c, t, n, w = self._geometry(position, volume)
        i, k = self._index, self._section
        x0, x1 = self._columns(np.asarray(position, dtype=float))
        V = np.asarray(volume, dtype=float).take(i)
        s_xx, s_yy, s_xy = (_field(s, self.n, name).take(i) for s, name in
                            ((sxx, "sxx"), (syy, "syy"), (sxy, "sxy")))
        t0, t1, n0, n1 = t[:, 0].take(k), t[:, 1].take(k), n[:, 0].take(k), n[:, 1].take(k)
        s_tt = t0 ** 2 * s_xx + 2 * t0 * t1 * s_xy + t1 ** 2 * s_yy
        s_tn = t0 * n0 * s_xx + (t0 * n1 + t1 * n0) * s_xy + t1 * n1 * s_yy
        eta = (x0 - c[:, 0].take(k)) * n0 + (x1 - c[:, 1].take(k)) * n1
        strip = V / w.take(k)  # strip height, m
        return {
            "axial_force": width * self._sum(s_tt * strip),
            "shear_force": width * self._sum(s_tn * strip),
            "bending_moment": -width * self._sum(s_tt * eta * strip),
            "centroid": c,
            "tangent": t,
        }

    def average(self, values, volume) -> np.ndarray:
        """Volume-weighted mean of a per-particle field over each section, shape (k, ...) in the
        field's units; ``volume`` (n,) in m^2."""
        v = _field(values, self.n, "values")
        V = _field(volume, self.n, "volume").take(self._index)
        if v.ndim == 1:
            return self._sum(V * v.take(self._index)) / self._sum(V)
        v = v[self._index]
        weighted = (V.reshape((-1,) + (1,) * (v.ndim - 1)) * v).reshape(v.shape[0], -1)
        total = np.column_stack([self._sum(weighted[:, c]) for c in range(weighted.shape[1])])
        return total.reshape((self.count,) + v.shape[1:]) / self._sum(V).reshape((-1,) + (1,) * (v.ndim - 1))

    def bending_curvature(self, reference_position, F, volume) -> np.ndarray:
        """Bending curvature kappa (1/m) of each section from the axial strain of its fibres: the
        volume-weighted least-squares slope of eps = |F e_x| - 1 (the stretch of a reference axial
        fibre, rigid rotation removed) against the reference coordinate Y through the thickness,
        kappa = -d eps / dY. The sign of ``resultants``' M: kappa > 0 sagging, so an elastic
        section has M = E I kappa. ``F`` (n, d, d); ``volume`` (n,) the weights (m^2)."""
        Y = _field(reference_position, self.n, "reference_position")[:, 1]
        F = np.asarray(F, dtype=float)
        eps = np.linalg.norm(F[:, :, 0], axis=1) - 1.0
        Ym = self.average(Y, volume)
        em = self.average(eps, volume)
        i, k = self._index, self._section
        dY = Y.take(i) - Ym.take(k)
        V = _field(volume, self.n, "volume").take(i)
        return -self._sum(V * dY * (eps.take(i) - em.take(k))) / self._sum(V * dY * dY)

    def profile(self, section_index: int, position, values, volume=None):
        """Through-thickness profile of a field on one section: (eta, values) sorted by eta.

        eta (m) is the distance from the section centroid along the normal n of ``resultants``.
        The centroid is volume-weighted when ``volume`` (n,) is given, an unweighted mean otherwise
        (the same on a uniform lattice).
        """
        return self.profiles([section_index], position, values, volume)[0]

    def profiles(self, section_indices, position, values, volume=None) -> list:
        """``profile`` of several sections of one state, [(eta, values), ...] in the order given;
        the sections' geometry is computed once for all of them."""
        for k in section_indices:
            if not -self.count <= k < self.count:
                raise IndexError(f"section_index {k} out of range for {self.count} sections")
        c, _, n, _ = self._geometry(position, volume)
        x = np.asarray(position, dtype=float)
        v = _field(values, self.n, "values")
        out = []
        for k in section_indices:
            m = self.members[k]
            eta = (x[m] - c[k]) @ n[k]
            order = np.argsort(eta, kind="stable")
            out.append((eta[order], v[m][order]))
        return out


class ReferenceGradient:
    """The corrected SPH gradient of the reference configuration, built once: pairs, kernel
    gradients and the correction B0 depend on the reference positions only, so a run that samples
    F many times (the cantilever probes) pays for them once. ``deformation_gradient(position)``
    gives F (n,2,2), dimensionless:
    F_i = [sum_j V0_j (x_j - x_i) (x) grad0 W_ij] B0_i,  B0_i = [sum_j V0_j (X_j - X_i) (x) grad0 W_ij]^-1.

    Positions in m, ``reference_volume`` (n,) in m^2, ``h`` the smoothing length (m). The correction
    makes F exact for any affine motion wherever B0 exists; where the moment matrix is singular
    (det < 1e-6, e.g. a particle with collinear or no neighbours) the plain gradient is returned.
    2D or 3D by the shape of ``reference_position`` (n, d); F is then (n, d, d) and volumes are
    m^2 (2D) or m^3 (3D).
    """

    def __init__(self, reference_position, reference_volume, kernel_name: str, h: float):
        X = np.asarray(reference_position, dtype=float)
        if X.ndim != 2 or X.shape[1] not in (2, 3):
            raise ValueError(f"reference_position must have shape (n, 2) or (n, 3), got {X.shape}")
        n, self.dim = X.shape
        V0 = _field(reference_volume, n, "reference_volume")
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"h must be a finite value > 0 m, got {h!r}")
        ker = kernel(kernel_name, self.dim)
        pairs = neighbour_pairs(X, ker.support * h)
        self.n, self._V0 = n, V0
        self._i, self._j = np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1])
        D = X[self._j] - X[self._i]
        r = np.linalg.norm(D, axis=1)
        # grad_i W_ij = dW/dr (X_i - X_j)/r; grad_j W_ji is its negative and (x_i - x_j) flips too, so
        # the pair adds the same tensor g to both ends, weighted by the other particle's volume.
        self._g = (-ker.dW(r, h) / r)[:, None] * D  # grad_i W_ij with the sign folded in, 1/m^3
        # Each pair adds to both of its ends, weighted by the other end's volume: a per-particle
        # pair sum is then one bincount per component and end, over contiguous per-pair arrays.
        self._w_i, self._w_j = V0[self._j], V0[self._i]  # weight at end i (other: j) and at end j
        K = self._pair_sum(D)
        # Identity where the correction is singular (plain gradient).
        ok = np.linalg.det(K) >= _DET_MIN
        B = np.broadcast_to(np.eye(self.dim), K.shape).copy()
        B[ok] = np.linalg.inv(K[ok])
        self._B = B
        # F_i = sum over the pairs of i of d (x) (V0_other g B0_i): the correction folded into one
        # vector per pair end at set-up, so a state costs a gather of pair differences and bincounts.
        self._c_i = np.ascontiguousarray((self._w_i[:, None] * np.einsum("pb,pbc->pc", self._g, B[self._i])).T)
        self._c_j = np.ascontiguousarray((self._w_j[:, None] * np.einsum("pb,pbc->pc", self._g, B[self._j])).T)

    def _end_sum(self, dT, c_i, c_j) -> np.ndarray:
        """out_a = sum over the pairs p with end a of d_p (x) c_p,a, (n, d, d); dT (d, pairs) one
        difference per pair, c_i and c_j (d, pairs) the vectors at ends i and j."""
        n, dim = self.n, self.dim
        out = np.empty((n, dim, dim))
        for a in range(dim):
            for b in range(dim):
                out[:, a, b] = (np.bincount(self._i, weights=dT[a] * c_i[b], minlength=n)
                                + np.bincount(self._j, weights=dT[a] * c_j[b], minlength=n))
        return out

    def _pair_sum(self, d) -> np.ndarray:
        """sum_j V0_j d_ij (x) g_ij per particle, for pair differences d (pairs, d)."""
        gT = self._g.T
        return self._end_sum(np.ascontiguousarray(d.T), self._w_i * gT, self._w_j * gT)

    def deformation_gradient(self, position) -> np.ndarray:
        x = _field(position, self.n, "position")
        if x.shape != (self.n, self.dim):
            raise ValueError(f"position must have shape {(self.n, self.dim)}, got {x.shape}")
        # Row by row: a gather from a contiguous row is much cheaper than a fancy index of (d, n).
        d = np.empty((self.dim, self._i.size))
        for a in range(self.dim):
            row = np.ascontiguousarray(x[:, a])
            np.subtract(row.take(self._j), row.take(self._i), out=d[a])
        return self._end_sum(d, self._c_i, self._c_j)


def deformation_gradient(reference_position, position, reference_volume, kernel_name: str,
                         h: float) -> np.ndarray:
    """Deformation gradient F (n,d,d) of one state; see ``ReferenceGradient`` (which to prefer
    when F is wanted at many states of the same body)."""
    return ReferenceGradient(reference_position, reference_volume, kernel_name, h).deformation_gradient(position)


def green_lagrange_strain(F) -> np.ndarray:
    """Green-Lagrange strain E = (F^T F - I)/2, dimensionless, on reference axes; F is (n,d,d)."""
    F = np.asarray(F, dtype=float)
    return 0.5 * (np.swapaxes(F, -1, -2) @ F - np.eye(F.shape[-1]))


def engineering_shear_strain(F) -> np.ndarray:
    """Engineering shear strain 2 E_xy = (F^T F)_xy (reference axes), dimensionless, shape (n,)."""
    F = np.asarray(F, dtype=float)
    return np.einsum("...k,...k->...", F[..., :, 0], F[..., :, 1])


def hinge_location(centres, rate, x_tip: float, threshold: float):
    """Distance from the tip |x_tip - centre| (m) of the section with the largest ``rate``.

    ``rate`` is a section-averaged plastic strain rate (1/s), shape (k,) or (n_times, k) for a
    time series; NaN entries are ignored. Returns NaN (per time) when max rate <= threshold, as
    no hinge is active then.
    """
    centres = np.asarray(centres, dtype=float)
    rate = np.asarray(rate, dtype=float)
    if rate.shape[-1:] != centres.shape:
        raise ValueError(f"rate must end with one entry per section ({centres.size}), got {rate.shape}")
    r = np.where(np.isnan(rate), -np.inf, rate)
    best = np.argmax(r, axis=-1)
    peak = np.take_along_axis(r, np.expand_dims(best, -1), -1)[..., 0]
    d = np.abs(x_tip - centres[best])
    out = np.where(peak > threshold, d, np.nan)
    return float(out) if out.ndim == 0 else out


def first_crossing(times, values, level: float) -> float:
    """First time (s, or the unit of ``times``) at which ``values`` reaches ``level``, from either
    side, linearly interpolated between samples; ``times[0]`` if it starts there, NaN if never.
    Non-finite samples are skipped."""
    t = np.asarray(times, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.shape != v.shape or t.ndim != 1:
        raise ValueError(f"times and values must be 1D of equal length, got {t.shape} and {v.shape}")
    keep = np.isfinite(t) & np.isfinite(v)
    t, v = t[keep], v[keep]
    if t.size == 0:
        return float("nan")
    s = np.sign(v - level)
    if s[0] == 0:
        return float(t[0])
    # The first sample on the level or on its other side ends the bracketing interval.
    hit = np.nonzero(s != s[0])[0]
    if hit.size == 0:
        return float("nan")
    k = hit[0]
    return float(t[k - 1] + (level - v[k - 1]) / (v[k] - v[k - 1]) * (t[k] - t[k - 1]))
