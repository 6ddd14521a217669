"""Track supports and bare-track receptances (no wheels on the rail).

Discrete supports (the seed's section 5.1 method with no wheels): an infinite Timoshenko rail carrying N
point supports of dynamic stiffness Z_s (seed eq. 18) at arbitrary positions, solved once per frequency
for all force points together. Continuous support: the same rail on a two-layer foundation (pad, sleeper
mass, ballast per metre) in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft as sfft

from noisepred.beam import Rail, timoshenko_receptance

#: Frequencies solved together in one batched dense solve (bounds memory: chunk * N^2 * 16 bytes).
_CHUNK = 48
#: Bound on the working arrays of periodic_track (frequencies x bays x force points) [bytes].
_PERIODIC_BYTES = 2 * 2**20


@dataclass(frozen=True)
class Support:
    """Pad - sleeper - ballast support (seed section 3.1, eq. 18).

    pad_stiffness K_p [N/m], pad_loss eta_p [-], ballast_stiffness K_b [N/m], ballast_loss eta_b [-],
    sleeper_mass M_s [kg] (the half-sleeper under one rail), spacing d [m]; sleeper_length and
    sleeper_width [m]: the radiating top face of that half-sleeper (used only for sleeper radiation).
    """

    pad_stiffness: float
    pad_loss: float
    ballast_stiffness: float
    ballast_loss: float
    sleeper_mass: float
    spacing: float
    sleeper_length: float = 1.25
    sleeper_width: float = 0.25


def support_impedance(support: Support, omega: np.ndarray) -> np.ndarray:
    """Dynamic stiffness of one support Z_s [N/m] at the rail, seed eq. 18:
    Z_s = K_p (K_b - M_s omega^2) / (K_p + K_b - M_s omega^2), with K_p, K_b complex (1 + i eta).
    omega [rad/s]."""
    kp = support.pad_stiffness * (1 + 1j * support.pad_loss)
    kb = support.ballast_stiffness * (1 + 1j * support.ballast_loss)
    q = kb - support.sleeper_mass * np.asarray(omega, dtype=float) ** 2
    return kp * q / (kp + q)


def sleeper_transmissibility(support: Support, omega: np.ndarray) -> np.ndarray:
    """Sleeper displacement per unit rail displacement at a support [-]: K_p / (K_p + K_b - M_s omega^2)
    (force balance on the sleeper mass of seed eq. 18). omega [rad/s]."""
    kp = support.pad_stiffness * (1 + 1j * support.pad_loss)
    kb = support.ballast_stiffness * (1 + 1j * support.ballast_loss)
    return kp / (kp + kb - support.sleeper_mass * np.asarray(omega, dtype=float) ** 2)


def continuous_foundation(support: Support, omega: np.ndarray) -> np.ndarray:
    """Foundation dynamic stiffness per metre s [N/m^2] of a continuous two-layer support: seed eq. 18 with
    pad stiffness, sleeper mass and ballast stiffness per metre (K_p / d, M_s / d, K_b / d)."""
    return support_impedance(support, omega) / support.spacing


def continuous_receptance(
    rail: Rail, support: Support, omega: np.ndarray, z_response: np.ndarray, z_force: np.ndarray
) -> np.ndarray:
    """Receptance [m/N] of a continuously supported Timoshenko rail (two-layer foundation), closed form.

    omega [rad/s] (F,), z_response [m] (R,), z_force [m] (W,). Returns (F, R, W).
    """
    dist = np.subtract.outer(np.asarray(z_response, float), np.asarray(z_force, float))
    return timoshenko_receptance(rail, omega, dist, continuous_foundation(support, omega))


def free_rail_matrix(rail: Rail, omega: np.ndarray, z_a: np.ndarray, z_b: np.ndarray) -> np.ndarray:
    """Free-rail receptance alpha^RT(z_a, z_b) [m/N], shape (F, A, B), evaluated once per distinct
    distance (evenly spaced points share most distances)."""
    dist = np.abs(np.subtract.outer(np.asarray(z_a, float), np.asarray(z_b, float)))
    unique, inverse = np.unique(np.round(dist, 9), return_inverse=True)
    return timoshenko_receptance(rail, omega, unique)[:, inverse.reshape(dist.shape)]


@dataclass(frozen=True)
class BareTrack:
    """Bare discretely supported track, reduced to force points W and response points R.

    receptance: alpha(z_R, z_W) [m/N], (F, R, W); force_receptance: alpha(z_W, z_W) [m/N], (F, W, W);
    bands: the response on a grid around each force (see :func:`periodic_track`), (F, W, L), if asked.
    """

    receptance: np.ndarray
    force_receptance: np.ndarray
    bands: np.ndarray | None = None


def discrete_track(
    rail: Rail,
    support_z: np.ndarray,
    support_stiffness: np.ndarray,
    omega: np.ndarray,
    z_force: np.ndarray,
    z_response: np.ndarray,
) -> BareTrack:
    """Infinite rail on N discrete supports (seed eqs. 14, 16, 19, 20 with no wheels).

    The support reactions P_s = -Z_s u(z_s) solve (I + diag(Z_s) G_ss) w = diag(Z_s) G_sW with w = -P_s per
    unit force at each force point; then alpha(z, z_W) = G(z, z_W) - G(z, z_s) w (eq. 20). One batched
    solve per frequency chunk covers every force point (all right-hand sides together).

    support_z [m] (N,), support_stiffness Z_s [N/m] (F,) or (F, N), omega [rad/s] (F,), z_force [m] (W,),
    z_response [m] (R,).
    """
    omega = np.atleast_1d(np.asarray(omega, float))
    sz = np.asarray(support_z, float)
    zw = np.asarray(z_force, float)
    zr = np.asarray(z_response, float)
    zs = np.broadcast_to(np.asarray(support_stiffness).reshape(omega.size, -1), (omega.size, sz.size))
    nf, n, nw = omega.size, sz.size, zw.size
    receptance = np.empty((nf, zr.size, nw), complex)
    force_receptance = np.empty((nf, nw, nw), complex)
    eye = np.eye(n)
    for lo in range(0, nf, _CHUNK):
        sl = slice(lo, lo + _CHUNK)
        w = omega[sl]
        g_ss = free_rail_matrix(rail, w, sz, sz)
        g_sw = free_rail_matrix(rail, w, sz, zw)
        z = zs[sl][:, :, None]
        react = np.linalg.solve(eye + z * g_ss, z * g_sw)
        receptance[sl] = free_rail_matrix(rail, w, zr, zw) - free_rail_matrix(rail, w, zr, sz) @ react
        force_receptance[sl] = free_rail_matrix(rail, w, zw, zw) - np.swapaxes(g_sw, 1, 2) @ react
    return BareTrack(receptance, force_receptance)


def support_layout(z_min: float, z_max: float, spacing: float, beyond: int, offset: float = 0.0) -> np.ndarray:
    """Support positions [m] on the grid offset + n d covering [z_min, z_max] and ``beyond`` supports
    further on each side (the truncated model of seed section 5.1)."""
    first = np.floor((z_min - offset) / spacing) - beyond
    last = np.ceil((z_max - offset) / spacing) + beyond
    return offset + spacing * np.arange(first, last + 1)


def _bloch_radius(q: np.ndarray, a: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Largest |lambda| < 1 of the Bloch propagation constants of the periodic track, per frequency.

    Dispersion relation of an infinite rail on identical supports Z every d (from the lattice sum
    G^(theta) below): 1 + Z sum_j a_j (1 - q_j^2) / (1 + q_j^2 - q_j t) = 0, t = 2 cos(theta) = lambda +
    1/lambda, q_j = e^{-i k_j d}: a quadratic in t. q, a: (F, 2); z: (F,).
    """
    p = 1 + q**2
    b = a * (1 - q**2)
    c2 = q[:, 0] * q[:, 1]
    c1 = -(p[:, 0] * q[:, 1] + p[:, 1] * q[:, 0] + z * (b[:, 0] * q[:, 1] + b[:, 1] * q[:, 0]))
    c0 = p[:, 0] * p[:, 1] + z * (b[:, 0] * p[:, 1] + b[:, 1] * p[:, 0])
    disc = np.sqrt(c1**2 - 4 * c2 * c0)
    t = np.stack([(-c1 + disc) / (2 * c2), (-c1 - disc) / (2 * c2)], -1)
    lam = t / 2 - np.sqrt(t**2 / 4 - 1)
    lam = np.where(np.abs(lam) > 1, 1 / lam, lam)
    return np.abs(lam).max(axis=-1)


def bloch_decay(rail: Rail, support: Support, omega: np.ndarray) -> np.ndarray:
    """Decay rate [dB/m] of the slowest-decaying free (Bloch) wave of the infinite periodic track: the
    rate at which a response far from the force falls off, -20 lg |lambda| / d."""
    from noisepred.beam import timoshenko_waves

    k, a = timoshenko_waves(rail, omega)
    q = np.exp(-1j * k * support.spacing)
    return -20 * np.log10(_bloch_radius(q, a, support_impedance(support, omega))) / support.spacing


def lattice_size(rail: Rail, support: Support, omega: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Lattice wavenumbers K per frequency for :func:`periodic_track`. The support reactions decay along
    the track as |lambda|^|m| (the slowest Bloch wave, :func:`_bloch_radius`); sampling the Brillouin zone
    at K points aliases reactions K bays apart, and the reactions are kept within K/2 bays of the force.
    The free-rail sums carry a tail of up to 1 / (1 - |q|): K >= 64 with |lambda|^(K/2) < tol (1 - |q|),
    from a ladder of four sizes per octave (frequencies that share a size are solved together)."""
    from noisepred.beam import timoshenko_waves

    k, a = timoshenko_waves(rail, omega)
    q = np.exp(-1j * k * support.spacing)
    lam = _bloch_radius(q, a, support_impedance(support, omega))
    gain = 1 - np.minimum(np.abs(q).max(axis=-1), 1 - 1e-9)
    need = np.maximum(2 * np.log(tol * gain) / np.log(np.minimum(lam, 1 - 1e-9)), 64)
    ladder = 16 * np.ceil(4 * 2 ** (np.ceil(4 * np.log2(need / 64)) / 4))  # 4 sizes per octave from 64
    return ladder.astype(int)


def _geometric_scan(x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """y[n] = x[n] + q y[n - 1] along axis 1 (y starts at x[0]), q (F,), by doubling: after the step of
    shift s, y[n] holds sum_{k < 2s} q^k x[n - k] (a parallel prefix scan; |q| < 1 keeps it stable)."""
    y = x.copy()
    qs = q.astype(complex)[:, None, None]
    shift = 1
    while shift < x.shape[1]:
        y[:, shift:] += qs * y[:, :-shift]
        qs = qs * qs
        shift *= 2
    return y


def _sums_at(sums: np.ndarray, r: np.ndarray, half: int, lo: int, hi: int, decay: np.ndarray) -> np.ndarray:
    """The recursion sums L_j or R_j (sums (F, n, S), at bays lo - half .. hi - half) at relative bays r
    ((n_r,) or (C, W)): (F, *r.shape, S). Beyond the bays computed the sums continue geometrically (no
    reactions there): decay[:, n] = q_j^n."""
    top, bottom = hi - half, lo - half
    scale = decay[:, np.maximum(r - top, 0) + np.maximum(bottom - r, 0)]
    return sums[:, np.clip(r, bottom, top) - bottom] * scale[..., None]


def _periodic_response(
    rail: Rail,
    support: Support,
    omega: np.ndarray,
    xi_force: np.ndarray,
    xi: np.ndarray,
    rel: np.ndarray,
    tol: float,
    reach: int | None = None,
    points: int = 1,
) -> tuple[np.ndarray, np.ndarray | None]:
    """The sums of :func:`periodic_track` for unit forces at W points, force w at ``xi_force[w]`` [m] into
    its own bay. Returns the receptance (F, C, W) at C points given relative to each force (point c lies
    ``rel[c, w]`` bays from force w's bay, ``xi[c]`` [m] into its bay) and, with ``reach`` = B, the bands
    (F, W, 2 B + 1, P): every force's response at the ``points`` = P points l d / P of each bay -B .. B.

    Over the common denominators D_j = (1 - q_j e^{i theta})(1 - q_j e^{-i theta}), h_x = sum_j (alpha_j +
    beta_j e^{-i theta}) / D_j with alpha_j = a_j (e^{-i k_j xi} - q_j e^{-i k_j (d - xi)}), beta_j = a_j
    (e^{-i k_j (d - xi)} - q_j e^{-i k_j xi}), and e^{-i theta} is a shift by one bay. With more than five
    forces every force's reactions are mixed from the same two lattice sequences Q_j = IFFT(-Z_s / (1 +
    Z_s G) / D_j), shifted or not, and the point force from one unit source: the FFTs and the recursions
    are done once for five sequences, whatever the number of forces, and mixed per force only where a
    response is asked for. With fewer, each force's own sequence is cheaper."""
    from noisepred.beam import _wave_sum, timoshenko_waves

    d = support.spacing
    nw, nc = xi_force.size, xi.size
    omega = np.atleast_1d(omega)
    out = np.zeros((omega.size, nc, nw), complex)
    band = None if reach is None else np.zeros((omega.size, nw, 2 * reach + 1, points), complex)
    if nw == 0 or (nc == 0 and reach is None):
        return out, band
    k, a = timoshenko_waves(rail, omega)
    xi_band = np.arange(points) * d / points
    # the force's own bay: the free rail directly
    own_c, own_w = np.nonzero(rel == 0)
    out[:, own_c, own_w] = _wave_sum(k, a, np.abs(xi[own_c] - xi_force[own_w]))
    if band is not None:
        band[:, :, reach] = _wave_sum(k, a, np.abs(np.subtract.outer(xi_force, xi_band)))
    needed = [0, 1] + ([rel.min(), rel.max() + 1] if nc else [])  # L_j at rel, R_j at rel + 1; the force: 0, 1
    needed += [] if reach is None else [-reach, reach + 1]
    mixed = nw > 5
    columns = 5 if mixed else nw
    zs = support_impedance(support, omega)
    sizes = lattice_size(rail, support, omega, tol)
    bay = np.arange(-reach, reach + 2) if reach is not None else np.zeros(0, int)  # L at -B..B, R at -B+1..B+1
    groups = []
    apart = np.abs(rel)  # bays between each point and each force
    for size in np.unique(sizes):  # frequencies sharing K, in groups of bounded memory
        same = np.nonzero(sizes == size)[0]
        pairs = np.count_nonzero(apart <= size // 2)
        per_f = 16 * (5 * (size + 2) * columns + nc * nw + (12 if mixed else 4) * pairs + 8 * bay.size * nw)
        step = max(1, int(_PERIODIC_BYTES // per_f))
        groups += [(size, same[i : i + step]) for i in range(0, same.size, step)]
    pairs_for = None
    for size, sel in groups:
        if sel[-1] - sel[0] + 1 == sel.size:  # contiguous frequencies: work on views
            sel = slice(sel[0], sel[-1] + 1)
        if size != pairs_for:  # the groups of one size come one after another: their pairs once
            pairs_for = size
            half = size // 2
            # the point-force pairs within the lattice's reach; beyond it the reactions were dropped at the
            # tolerance, so the response is left at zero there (it is below tol of the point response)
            cp, wp = np.nonzero(apart <= half)
            r_p, pair = rel[cp, wp], np.arange(cp.size)
            if mixed and nc:  # with fewer distinct bays than pairs / forces, mix per force on those bays
                bays_p, index_p = np.unique(r_p, return_inverse=True)
                by_bay = bays_p.size * nw < r_p.size
        theta = 2 * np.pi * np.arange(size) / size
        kk, aa, z = k[sel], a[sel], zs[sel]
        nf = kk.shape[0]
        q = np.exp(-1j * kk * d)  # (f, 2)
        inv = np.stack([1 / ((1 + q[:, j, None] ** 2) - q[:, j, None] * (2 * np.cos(theta))) for j in range(2)], -1)
        lattice = inv @ (aa * (1 - q**2))[:, :, None]  # G = sum_j a_j (1 - q_j^2) / D_j: (f, K, 1)
        to_left = np.exp(-1j * kk[:, :, None] * (d - xi_force))  # e^{-i k_j (d - xi_x)}: (f, 2, W)
        to_right = np.exp(-1j * kk[:, :, None] * xi_force)  # e^{-i k_j xi_x}
        qq = q[:, :, None]
        mix = np.concatenate(
            [aa[:, :, None] * (to_right - qq * to_left), aa[:, :, None] * (to_left - qq * to_right)], 1
        )
        spectra = inv if mixed else inv @ mix[:, :2] + (np.exp(-1j * theta)[None, :, None] * inv) @ mix[:, 2:]
        seq = sfft.ifft(spectra * (-z[:, None, None] / (1 + z[:, None, None] * lattice)), axis=1)  # m mod K
        # the reaction sequences at m = -half .. half + 1 (|m| < half kept); mixed: Q_0, Q_1, both shifted
        # by one bay, and an empty column for the unit source
        x = np.zeros((nf, size + 2, columns), complex)
        x[:, half : 2 * half, : seq.shape[2]] = seq[:, :half]
        x[:, 1:half, : seq.shape[2]] = seq[:, size - half + 1 :]
        if mixed:
            x[:, 1:, 2:4] = x[:, :-1, :2]
        lo, hi = np.clip([min(needed), max(needed)], -half, half + 1) + half  # the bays needed, as indices
        powers = np.empty((nf, max(lo, size + 1 - hi, 1) + 1, 2), complex)  # q_j^n for the sums up to lo, from hi
        powers[:, 0], powers[:, 1:] = 1, q[:, None]
        np.cumprod(powers, axis=1, out=powers)
        decay = q[:, None, :] ** np.arange(max(-min(needed), max(needed)) + 2)[None, :, None]  # continuations
        out_g = out[sel]  # a copy if sel is not a slice, written back below
        band_g = None if band is None else band[sel]
        for j in range(2):
            pj, dec = powers[:, :, j], decay[:, :, j]
            seg_l, seg_r = x[:, lo : hi + 1].copy(), x[:, lo : hi + 1].copy()
            seg_l[:, 0] = np.einsum("fm,fms->fs", pj[:, lo::-1], x[:, : lo + 1])  # L_j at the first bay
            seg_r[:, -1] = np.einsum("fm,fms->fs", pj[:, : size + 2 - hi], x[:, hi:])  # R_j at the last
            # the point force itself is a source too: into L_j at bay 1 and R_j at bay 0, through the same sums
            if mixed:
                seg_l[:, half + 1 - lo, 4] += 1
                seg_r[:, half - lo, 4] += 1
                mix_l = np.concatenate([mix, to_left[:, j, None]], 1)  # (f, 5, W)
                mix_r = np.concatenate([mix, to_right[:, j, None]], 1)
            else:
                seg_l[:, half + 1 - lo] += to_left[:, j]
                seg_r[:, half - lo] += to_right[:, j]
            left = _geometric_scan(seg_l, q[:, j])  # L_j[m], m = lo - half .. hi - half
            right = np.ascontiguousarray(_geometric_scan(seg_r[:, ::-1], q[:, j])[:, ::-1])  # R_j[m]
            if nc:
                phase = np.exp(-1j * kk[:, j, None] * xi)  # e^{-i k_j xi_z}: (f, C)
                near, far = aa[:, j, None] * phase, aa[:, j, None] * q[:, j, None] / phase  # far: e^{-i k_j (d - xi_z)}
                if not mixed:  # each force's own sums, picked per pair
                    sums_l = _sums_at(left, r_p, half, lo, hi, dec)[:, pair, wp]
                    sums_r = _sums_at(right, r_p + 1, half, lo, hi, dec)[:, pair, wp]
                elif by_bay:  # mixed per force on the distinct bays, then picked per pair
                    sums_l = (_sums_at(left, bays_p, half, lo, hi, dec) @ mix_l)[:, index_p, wp]
                    sums_r = (_sums_at(right, bays_p + 1, half, lo, hi, dec) @ mix_r)[:, index_p, wp]
                else:  # mixed per pair
                    sums_l = np.einsum("fps,fsp->fp", _sums_at(left, r_p, half, lo, hi, dec), mix_l[:, :, wp])
                    sums_r = np.einsum("fps,fsp->fp", _sums_at(right, r_p + 1, half, lo, hi, dec), mix_r[:, :, wp])
                out_g[:, cp, wp] += near[:, cp] * sums_l + far[:, cp] * sums_r
            if band is not None:
                phase = np.exp(-1j * kk[:, j, None] * xi_band)  # (f, P)
                near, far = aa[:, j, None] * phase, aa[:, j, None] * q[:, j, None] / phase
                sums_l = _sums_at(left, bay[:-1], half, lo, hi, dec)  # (f, 2B + 1, S)
                sums_r = _sums_at(right, bay[1:], half, lo, hi, dec)
                if mixed:
                    sums_l, sums_r = sums_l @ mix_l, sums_r @ mix_r  # (f, 2B + 1, W)
                band_g += np.swapaxes(sums_l, 1, 2)[..., None] * near[:, None, None, :]  # (f, W, 2B + 1, P)
                band_g += np.swapaxes(sums_r, 1, 2)[..., None] * far[:, None, None, :]
        out[sel] = out_g
        if band is not None:
            band[sel] = band_g
    return out, band


def periodic_track(
    rail: Rail,
    support: Support,
    omega: np.ndarray,
    z_force: np.ndarray,
    z_response: np.ndarray,
    first_support: float = 0.0,
    tol: float = 1e-10,
    reach: int | None = None,
    points_per_bay: int = 1,
) -> BareTrack:
    """Exact receptances of an infinite rail on infinitely many identical, evenly spaced supports.

    Supports at s_n = first_support + n d for every integer n (no truncation). Write a point x as
    s_{n_x} + xi (0 <= xi < d), the free-rail Green's function alpha(x) = sum_j a_j e^{-i k_j |x|}
    (beam.timoshenko_waves) and q_j = e^{-i k_j d}. The support equations of seed eqs. 16 and 19 (no
    wheels), P_n + Z_s sum_m alpha((n - m) d) P_m = -Z_s alpha(s_n - x), are a discrete convolution,
    diagonal in the Bloch wavenumber theta:

        P(theta) = -Z_s h_x(theta) / (1 + Z_s G(theta)),
        h_x(theta) = sum_n alpha(s_n - x) e^{-i n theta}
                   = e^{-i n_x theta} sum_j a_j [e^{-i k_j (d - xi)} A_j(theta) + e^{-i k_j xi} B_j(theta)],
        A_j = e^{-i theta} / (1 - q_j e^{-i theta}),  B_j = 1 / (1 - q_j e^{i theta}),  G = h at xi = 0.

    P(theta) has no free-rail poles (h and G share them), so its inverse FFT over K points gives the
    reactions P_n of the whole infinite track (:func:`lattice_size`). The response is then seed eq. 20
    summed over every support and the force itself, with two recursions per wave (z in bay p):

        alpha(z, x) = sum_j a_j [e^{-i k_j xi_z} L_j[p] + e^{-i k_j (d - xi_z)} R_j[p + 1]]   (p != n_x),
        L_j[p] = P_p + q_j L_j[p - 1],   R_j[p] = P_p + q_j R_j[p + 1],

    where the force enters L_j as a source e^{-i k_j (d - xi)} at bay n_x + 1 and R_j as e^{-i k_j xi} at
    bay n_x; in the force's own bay the free-rail term alpha(z - x) is added directly. Everything is
    relative to the force's bay and the sums are needed only over the bays spanned, so the cost per force
    and frequency is one FFT of K plus the response points. A response point more than K/2 bays from a
    force gets zero from it: the reactions that far out were dropped at the lattice tolerance
    (:func:`lattice_size`), so the response there is below tol of the point response, and the work grows
    with the pairs of points within reach, not with every force times every point. support: Support (eq. 18
    impedance), omega [rad/s] (F,), z_force [m] (W,), z_response [m] (R,).

    With ``reach`` = B, also the response around each force: at the P = ``points_per_bay`` points
    s_n + l d / P of every bay n within B bays of the force's bay, as BareTrack.bands (F, W, (2 B + 1) P),
    bay-major; row w starts at the support B bays before force w's bay, and the first point of each bay is
    the rail displacement at a support.
    """
    omega = np.atleast_1d(np.asarray(omega, float))
    zw, zr = np.asarray(z_force, float), np.asarray(z_response, float)
    d = support.spacing
    pts = np.concatenate([zr, zw])
    n_pt = np.floor((pts - first_support) / d + 1e-12).astype(int)
    xi = pts - first_support - n_pt * d
    n_w, xi_w = n_pt[zr.size :], xi[zr.size :]
    out, bands = _periodic_response(
        rail, support, omega, xi_w, xi, n_pt[:, None] - n_w[None, :], tol, reach, points_per_bay
    )
    if bands is not None:
        bands = bands.reshape(omega.size, zw.size, -1)
    return BareTrack(out[:, : zr.size], out[:, zr.size :], bands)


@dataclass(frozen=True)
class TruncationChoice:
    """Outcome of :func:`choose_truncation`: supports beyond the region on each side, the support positions
    [m], and the largest change [dB] of the probe point receptances when that count was doubled."""

    beyond: int
    support_z: np.ndarray
    change_db: float


def choose_truncation(
    rail: Rail,
    support_z_of: callable,
    support_stiffness: np.ndarray,
    omega: np.ndarray,
    z_probe: np.ndarray,
    tol_db: float = 0.01,
    start: int = 20,
    limit: int = 2560,
) -> TruncationChoice:
    """Smallest count n (start, 2 start, 4 start, ...) of supports beyond the region for which doubling it
    changes the point receptances at ``z_probe`` [m] by less than ``tol_db`` at every frequency (the
    convergence criterion of the truncated model, seed section 5.1). ``support_z_of(n)`` gives the support
    positions for n; support_stiffness Z_s [N/m] (F,). Raises InputError when ``limit`` is reached."""
    from noisepred.errors import InputError

    def point_db(n):
        bare = discrete_track(rail, support_z_of(n), support_stiffness, omega, z_probe, np.zeros(0))
        return 20 * np.log10(np.abs(np.diagonal(bare.force_receptance, axis1=1, axis2=2)))

    n, level = start, point_db(start)
    while 2 * n <= limit:
        doubled = point_db(2 * n)
        change = float(np.max(np.abs(doubled - level)))
        if change < tol_db:
            return TruncationChoice(n, support_z_of(n), change)
        n, level = 2 * n, doubled
    raise InputError(
        f"support truncation: {limit} supports beyond the region still change the point receptance by "
        f"more than {tol_db} dB; raise the damping or give supports.count explicitly"
    )
