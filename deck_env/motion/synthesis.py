"""SCONE-like synthetic six-DOF deck-motion records: the project's embedded default data.

The seed paper's data (SCONE, LAMP simulations of a DDG-51-type hull) are 30-minute, 20 Hz,
six-DOF records in "low/moderate/high" heave- and roll-rate conditions with five random wave-phase
realizations each (``../shared/reference/ship-and-approach-facts.md``, "The seed paper"). The
files are not public, so :func:`synthesize` makes stand-ins from linear sea and ship-response
physics. Two sea models (:data:`SEA_MODELS`):

**Short-crested** (``sea="short-crested"``, the default), as unpredictable as measured ship
motion is (facts file, "Realistic seas"):

- each realization draws its own sea (:mod:`deck_env.motion.seas`: ranges and sources): a
  JONSWAP wind sea of its own Hs, Tp and gamma (Bales sea-state ranges), its own mean heading
  and spreading, and a swell from another direction, so the splits differ in spectrum, not only
  in phases;
- the wind sea is discretised as in the long-crested model; every component has its own
  direction drawn from Mitsuyasu's frequency-dependent cos-2s (narrow near the peak, broad in
  the tail), so heave, roll and pitch are no longer driven by one coherent wave train; the
  swell has ``n_components // 8`` components of its own;
- the ship's heading and speed wander slowly (sums of slow sinusoids; RMS and time scale in
  :class:`~deck_env.motion.seas.SeaRanges`, *assumed*): each component's encounter phase is
  ``omega t - k e.P(t) + phi`` along the ship's track ``P(t)`` and its relative heading changes
  with the heading, so encounter frequencies move along the record. The sum is taken over
  6.4 s chunks with the phase linear between its exact values at the chunk edges and the
  responses linear between theirs (continuous motion; the velocity's encounter frequency steps
  at the edges by the wander's change over one chunk; tests/deck_env/motion/test_seas.py
  bounds the effect on the velocity);
- roll damping is linear + quadratic (:class:`~deck_env.motion.hulls.Hull`
  ``roll_damping_quadratic``), replaced by the equivalent linear ratio of **stochastic
  linearisation** (:func:`deck_env.motion.response.equivalent_roll_damping`) at the record's
  mean heading and speed, solved as a fixed point; the ratio is in
  ``metadata.extra["roll_damping_equivalent"]``;
- components whose encounter frequency falls below ``OMEGA_E_MIN`` anywhere on the record are
  excluded (their energy share is recorded).

**Long-crested** (``sea="long-crested"``): the project's first model, kept bit for bit so that
earlier results can be reproduced:

- a JONSWAP spectrum (:mod:`deck_env.motion.spectrum`) for a Bales sea state, discretised into
  ``n_components`` wave components, one per equal-width frequency bin at a jittered position
  inside the bin (so the frequencies are irregular and a 30-minute record never repeats);
  optionally short-crested with cos-2s spreading of one ``s`` (each component gets its own
  direction drawn from the spreading function);
- encounter frequencies for the ship's fixed speed and heading; components whose encounter
  frequency is below ``OMEGA_E_MIN`` (all following-sea components with ``omega_e <= 0`` and the
  nearly stationary ones, where the closed-form responses are not valid) are **excluded**, and
  the excluded fraction of wave energy is recorded in
  ``metadata.extra["excluded_energy_fraction"]``; linear roll damping.

Both: responses from :func:`deck_env.motion.response.transfer_functions` (Jensen-Mansour-Olsen
heave and pitch, a damped roll oscillator, simple surge/sway/yaw), all DOFs built from the same
components and phases; velocity and acceleration as the time derivatives of the component sums.

Determinism: everything random about a record comes from one seed, the realization's
``SeedSequence([SEED_TAG, crc32(condition), realization])`` (:func:`condition_seed`), or
``SeedSequence(seed)`` when ``seed`` is given. The wave phases are drawn from it directly; the
jitter of the component frequencies inside their bins and the cos-2s directions from its
children 0 and 1; the short-crested sea's parameters, its swell and its wander from children
2, 3 and 4, so the streams are independent of each other. Every realization therefore has its
own line spectrum (its own component frequencies and directions) as well as its own phases (and,
short-crested, its own sea): a model fitted on some realizations knows neither the phases nor
the exact frequencies of the others. The same realization (or ``seed``) gives the same record
bit for bit.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import zlib
from collections.abc import Callable, Iterable, Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from deck_env.motion.hulls import Hull, get_hull
from deck_env.motion.record import DOFS, MotionMetadata, MotionRecord
from deck_env.motion.response import KNOT, G, equivalent_roll_damping, transfer_functions
from deck_env.motion.seas import SeaDraw, SeaRanges, draw_sea, mitsuyasu_s
from deck_env.motion.spectrum import (
    SeaState,
    get_sea_state,
    jonswap,
    sample_cos2s_directions,
    sample_cos2s_directions_each,
)
from predictor.base import check_nonneg, check_positive

__all__ = [
    "CARRIER_CONDITIONS",
    "CONDITIONS",
    "CONDITION_NAMES",
    "Condition",
    "HULL_CONDITIONS",
    "DEFAULT_SEA",
    "OMEGA_E_MIN",
    "SEA_MODELS",
    "SEED_TAG",
    "WaveComponents",
    "clear_cache",
    "condition_seed",
    "conditions_for",
    "record_components",
    "scone_like_set",
    "synthesize",
    "wave_components",
    "wave_elevation",
]

SEED_TAG = 20_150_521  # fixed project tag mixed into every seed (an arbitrary stable integer)
_FREQUENCY_CHILD = 0  # spawn key (child of the realization's seed) of the frequency jitter
_DIRECTION_CHILD = 1  # spawn key of the cos-2s directions
_SEA_CHILD = 2  # spawn key of the short-crested sea's parameters (deck_env.motion.seas)
_SWELL_CHILD = 3  # spawn key of the swell's frequencies, directions and phases
_WANDER_CHILD = 4  # spawn key of the heading and speed wander
#: The sea models: ``"short-crested"`` (default: each realization its own directional wind sea
#: and swell, heading and speed wander, nonlinear roll damping) and ``"long-crested"`` (the
#: first model: one heading, the Bales mean sea for every realization, linear roll damping).
SEA_MODELS: tuple[str, ...] = ("short-crested", "long-crested")
DEFAULT_SEA = "short-crested"
_SWELL_BAND = (0.6, 2.0)  # swell band in units of its peak frequency (gamma 5: narrow)
_WANDER_CHUNK_S = 6.4  # [s] span over which the encounter phase is linear and H constant
_WANDER_STEP_S = 0.25  # [s] step of the ship-track integration
_WANDER_TONES = 8  # sinusoids in each wander process
OMEGA_E_MIN = 0.1  # [rad/s] encounter period > 63 s: excluded (see module docstring)
_BAND = (0.5, 4.0)  # discretised band in units of the peak frequency (< 0.5 % of m0 outside)
_CHUNK = 2048  # samples per time chunk (bounds memory: chunk x 2 n_components floats)


@dataclasses.dataclass(frozen=True)
class Condition:
    """A named synthesis condition: a Bales sea state, a heading and a speed; ``tp_range_s``
    [s] narrows the wind sea's peak period to a band of the condition's own (its most probable
    value then the band's middle), ``None`` keeps the Bales table's."""

    name: str
    sea_state: int
    heading_deg: float  # waves: 180 = head seas, 90 = beam seas from starboard, 0 = following
    speed_kn: float
    description: str
    tp_range_s: tuple[float, float] | None = None

    def sea(self) -> SeaState:
        """The condition's row of the Bales table, its peak period band applied."""
        ss = get_sea_state(self.sea_state)
        if self.tp_range_s is None:
            return ss
        lo, hi = self.tp_range_s
        return dataclasses.replace(ss, tp_s=0.5 * (lo + hi), tp_range_s=(lo, hi))


#: Our own labels (not SCONE's, whose sea states, headings and speeds are not published), chosen
#: so deck heave-rate and roll-rate RMS rise clearly low < moderate < high. Sea states and their
#: Hs / most-probable Tp: Bales (1983) (facts file, "Sea states"). ``moderate`` is the facts
#: file's sanity-check case (sea state 5, bow-quartering 135 deg, 15 kn); ``high`` is sea state 6
#: at the same heading and speed (the facts file: "sea state 6 roughly doubles the deck-point
#: figures"); ``low`` is sea state 4 30 deg off the bow. Measured with the DDG hull (30 min):
#: heave-rate RMS about 0.10 / 0.43 / 0.76 m/s and roll-rate RMS 0.09 / 0.43 / 1.7 deg/s (mean
#: of realizations 0-4). The conditions of every hull without its own (:data:`HULL_CONDITIONS`).
CONDITIONS = MappingProxyType(
    {
        "low": Condition("low", 4, 150.0, 15.0, "sea state 4, 30 deg off the bow, 15 kn"),
        "moderate": Condition("moderate", 5, 135.0, 15.0, "sea state 5, bow-quartering, 15 kn"),
        "high": Condition("high", 6, 135.0, 15.0, "sea state 6, bow-quartering, 15 kn"),
    }
)

#: The carrier's conditions (the ``cvn`` hull): a 317 m hull barely answers the short seas of
#: :data:`CONDITIONS` (its deck is nearly still there: docs/benchmarks/env.md), so its deck
#: moves in long-period seas, the sea states one step rougher. Peak periods 12-16 s (inside the
#: Bales 5-95 % range of sea states 5-7: facts file, "Sea states"; sea state 7 *recalled*),
#: head to bow seas (165 and 150 deg), 15 kn: our choice (*assumed*), made so that the default
#: ``moderate`` gives the fleet-like figures the env benchmark measures (ramp motion RMS
#: within 0.5-2.5 m, some passes under the 10 ft minimum, few off the limits).
CARRIER_CONDITIONS = MappingProxyType(
    {
        "low": Condition("low", 5, 165.0, 15.0, "sea state 5, Tp 12-16 s, 15 deg off the bow, "
                         "15 kn", (12.0, 16.0)),
        "moderate": Condition("moderate", 6, 165.0, 15.0, "sea state 6, Tp 12-16 s, 15 deg "
                              "off the bow, 15 kn", (12.0, 16.0)),
        "high": Condition("high", 7, 150.0, 15.0, "sea state 7, Tp 12-16 s, 30 deg off the "
                          "bow, 15 kn", (12.0, 16.0)),
    }
)
#: Hulls with conditions of their own (by hull name); every other hull has :data:`CONDITIONS`.
HULL_CONDITIONS = MappingProxyType({"cvn": CARRIER_CONDITIONS})


#: The condition names, in order of severity: the one list every package uses.
CONDITION_NAMES: tuple[str, ...] = tuple(CONDITIONS)


def conditions_for(hull: str | Hull = "ddg51") -> Mapping[str, Condition]:
    """The conditions of ``hull`` (a preset name or a ``Hull``): its own, or
    :data:`CONDITIONS`; the names are :data:`CONDITION_NAMES` for every hull."""
    return HULL_CONDITIONS.get(get_hull(hull).name, CONDITIONS)


def _get_condition(name: str | Condition, hull: str | Hull = "ddg51") -> Condition:
    if isinstance(name, Condition):  # a condition of the caller's own (or another hull's)
        return name
    table = conditions_for(hull)
    if isinstance(name, str) and name in table:
        return table[name]
    raise ValueError(f"unknown condition {name!r}; known: {sorted(table)}")


def condition_seed(condition: str, realization: int) -> np.random.SeedSequence:
    """The seed of ``(condition, realization)``: stable integers, never ``hash()``.

    The wave phases are drawn from it, the frequency jitter and directions from its children
    (module docstring, "Determinism").
    """
    return np.random.SeedSequence([SEED_TAG, zlib.crc32(condition.encode()), int(realization)])


@dataclasses.dataclass(frozen=True)
class WaveComponents:
    """Discretised sea: per component frequency [rad/s], amplitude [m], heading [rad], phase."""

    omega: np.ndarray
    amplitude: np.ndarray
    beta: np.ndarray
    phase: np.ndarray


def _child(seed: np.random.SeedSequence, key: int) -> np.random.SeedSequence:
    """Child ``key`` of ``seed``, as ``seed.spawn`` would make it, without mutating ``seed``."""
    return np.random.SeedSequence(
        seed.entropy, spawn_key=(*seed.spawn_key, key), pool_size=seed.pool_size
    )


def wave_components(
    hs: float,
    tp: float,
    heading_deg: float,
    gamma: float = 3.3,
    spreading_s: float | None = None,
    n_components: int = 400,
    seed: np.random.SeedSequence | int = 0,
) -> WaveComponents:
    """Discretise a JONSWAP sea into ``n_components`` irregularly spaced components.

    The band ``[0.5, 4] omega_p`` is cut into equal bins; each component sits at a uniformly
    jittered point in its bin with amplitude ``sqrt(2 S(omega) d_omega)``. ``seed`` (a
    ``SeedSequence`` or a non-negative int, e.g. :func:`condition_seed`) is the realization's
    seed: the phases are drawn from it, the jitter and the directions (with ``spreading_s``) from
    its children 0 and 1, so different seeds give different frequencies, directions and phases.
    """
    n = int(n_components)
    if n < 10:
        raise ValueError(f"n_components must be at least 10, got {n_components!r}")
    if not isinstance(seed, np.random.SeedSequence):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a SeedSequence or a non-negative int, got {seed!r}")
        seed = np.random.SeedSequence(int(seed))
    omega_p = 2.0 * math.pi / tp
    lo, hi = _BAND[0] * omega_p, _BAND[1] * omega_p
    d_omega = (hi - lo) / n
    jitter = np.random.default_rng(_child(seed, _FREQUENCY_CHILD)).random(n)
    omega = lo + (np.arange(n) + jitter) * d_omega
    amplitude = np.sqrt(2.0 * jonswap(omega, hs, tp, gamma) * d_omega)
    beta = np.full(n, math.radians(heading_deg))
    if spreading_s is not None:
        dir_rng = np.random.default_rng(_child(seed, _DIRECTION_CHILD))
        beta = beta + sample_cos2s_directions(dir_rng, n, spreading_s)
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, n)
    return WaveComponents(omega, amplitude, beta, phase)


def record_components(
    condition: str = "moderate",
    realization: int = 0,
    seed: int | None = None,
    *,
    heading_deg: float | None = None,
    hs: float | None = None,
    tp: float | None = None,
    gamma: float | None = None,
    spreading_s: float | None = None,
    n_components: int = 400,
    sea: str = DEFAULT_SEA,
    sea_ranges: SeaRanges | None = None,
    hull: str | Hull = "ddg51",
) -> WaveComponents:
    """The wave components :func:`synthesize` uses for these arguments (same meaning), before
    the exclusion of low encounter frequencies; for the short-crested sea the wind sea's
    components then the swell's, with their headings at the record's start (before the
    wander)."""
    if _check_sea(sea) == "short-crested":
        heading_fixed = heading_deg is not None
        cond, _, _, heading_deg, _, _ = _resolve(condition, hull, None, heading_deg, hs, tp)
        seed_seq = _seed_sequence(cond.name, realization, seed)
        return _short_crested_components(
            cond, hs, tp, heading_deg, gamma, spreading_s, n_components, seed_seq,
            SeaRanges() if sea_ranges is None else sea_ranges, heading_fixed).comps
    cond, _, _, heading_deg, hs, tp = _resolve(condition, hull, None, heading_deg, hs, tp)
    seed_seq = _seed_sequence(cond.name, realization, seed)
    return wave_components(hs, tp, heading_deg, 3.3 if gamma is None else gamma, spreading_s,
                           n_components, seed_seq)


def _seed_sequence(condition: str, realization: int, seed: int | None) -> np.random.SeedSequence:
    if isinstance(realization, bool) or not isinstance(realization, (int, np.integer)):
        raise ValueError(f"realization must be a non-negative integer, got {realization!r}")
    if realization < 0:
        raise ValueError(f"realization must be a non-negative integer, got {realization}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
                             or seed < 0):
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    return condition_seed(condition, int(realization)) if seed is None else (
        np.random.SeedSequence(int(seed)))


def _resolve(condition, hull, speed_kn, heading_deg, hs, tp):
    cond = _get_condition(condition, hull)
    ss = cond.sea()
    speed_kn = cond.speed_kn if speed_kn is None else float(speed_kn)
    heading_deg = cond.heading_deg if heading_deg is None else float(heading_deg)
    hs = ss.hs_m if hs is None else float(hs)
    tp = ss.tp_s if tp is None else float(tp)
    check_nonneg("speed_kn", speed_kn)
    if not math.isfinite(heading_deg):
        raise ValueError(f"heading_deg must be finite, got {heading_deg!r}")
    return cond, ss, speed_kn, heading_deg, hs, tp


def _time_vector(duration: float, fs: float) -> np.ndarray:
    check_positive("sample rate fs", fs)
    check_positive("duration", duration)
    n = int(math.floor(duration * fs + 1e-9)) + 1
    if n < 2:
        raise ValueError(f"duration {duration} s at {fs} Hz gives fewer than two samples")
    return np.arange(n, dtype=np.float64) / fs


def _fixed_order_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` summed in an order that depends on neither the BLAS library, its kernel nor its
    thread count (numpy's own einsum loop, not BLAS), so a record's samples, and with them its
    fingerprint and every cache key built on it, are the same bits in every process.

    An OpenBLAS product changes its last bits with the thread count (measured: the fingerprint of
    a synthesised record differed between 1 and 2 threads), which made one machine's cache miss
    its own tables and carried rounding into the sine engine's warm-started fits
    (docs/benchmarks/blas.md). About 4x slower than BLAS here: 0.6 s more per 30-min record.
    """
    return np.einsum("ij,kj->ik", a, np.ascontiguousarray(b.T), optimize=False)


def _sum_components(t: np.ndarray, omega_e: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """``Re{sum_i coef[i, j] exp(i omega_e[i] t)}`` for every column ``j``, chunked over time.

    The cos/sin matrix of one chunk's local times is computed once; each chunk's start phase is
    folded into the coefficients, so the whole record costs one ``(chunk, 2N) @ (2N, m)`` matrix
    product per chunk (:func:`_fixed_order_product`).
    """
    n = t.shape[0]
    dt = (t[-1] - t[0]) / (n - 1)
    m = min(_CHUNK, n)
    tau = np.arange(m, dtype=np.float64) * dt
    arg = np.outer(tau, omega_e)
    basis = np.concatenate([np.cos(arg), np.sin(arg)], axis=1)  # (m, 2N)
    out = np.empty((n, coef.shape[1]), dtype=np.float64)
    for i0 in range(0, n, m):
        i1 = min(i0 + m, n)
        start = np.exp(1j * omega_e * t[i0])[:, None] * coef  # (N, m_out)
        # Re{c e^{i w tau}} = Re(c) cos(w tau) - Im(c) sin(w tau)
        stacked = np.concatenate([start.real, -start.imag], axis=0)
        out[i0:i1] = _fixed_order_product(basis[: i1 - i0], stacked)
    return out


def _excluded_energy(comps: WaveComponents, keep: np.ndarray, speed_kn: float,
                     heading_deg: float) -> float:
    """The share of wave energy in the components left out (``~keep``); ``ValueError`` when
    every component is (following seas: nothing to synthesise)."""
    if not np.any(keep):
        raise ValueError(
            f"every wave component has an encounter frequency below {OMEGA_E_MIN} rad/s at "
            f"{speed_kn} kn, heading {heading_deg} deg (following seas); nothing to synthesise"
        )
    energy = comps.amplitude**2
    return float(energy[~keep].sum() / energy.sum())


def _build(
    condition, realization, duration, fs, hull, speed_kn, heading_deg, seed, hs, tp, gamma,
    spreading_s, n_components,
):
    cond, ss, speed_kn, heading_deg, hs, tp = _resolve(condition, hull, speed_kn, heading_deg,
                                                       hs, tp)
    hull_obj = get_hull(hull)
    seed_seq = _seed_sequence(cond.name, realization, seed)
    realization = int(realization)
    comps = wave_components(hs, tp, heading_deg, gamma, spreading_s, n_components, seed_seq)
    t = _time_vector(duration, fs)
    speed = speed_kn * KNOT
    k = comps.omega**2 / G
    omega_e_all = comps.omega - k * speed * np.cos(comps.beta)
    keep = omega_e_all > OMEGA_E_MIN
    excluded = _excluded_energy(comps, keep, speed_kn, heading_deg)
    H = transfer_functions(comps.omega[keep], comps.beta[keep], speed, hull_obj)
    omega_e = H["omega_e"]
    a = comps.amplitude[keep] * np.exp(1j * comps.phase[keep])
    cols = []
    for dof in DOFS:
        scale = 1.0 if dof in ("surge", "sway", "heave") else 180.0 / math.pi
        c = scale * H[dof] * a
        cols += [c, 1j * omega_e * c, -(omega_e**2) * c]
    cols.append(a)  # wave elevation at the CG
    out = _sum_components(t, omega_e, np.stack(cols, axis=1))
    disp = {d: out[:, 3 * i] for i, d in enumerate(DOFS)}
    vel = {d: out[:, 3 * i + 1] for i, d in enumerate(DOFS)}
    acc = {d: out[:, 3 * i + 2] for i, d in enumerate(DOFS)}
    meta = MotionMetadata(
        source="synthetic-scone-like",
        condition=cond.name,
        realization=realization,
        sea_state=ss.number,
        heading_deg=heading_deg,
        speed_kn=speed_kn,
        hull=hull_obj.name,
        extra={
            "sea": "long-crested",
            "hs_m": hs,
            "tp_s": tp,
            "gamma": gamma,
            "spreading_s": spreading_s,
            "n_components": int(n_components),
            "n_components_used": int(keep.sum()),
            "excluded_energy_fraction": excluded,
            "seed": None if seed is None else int(seed),
            # the realization's seed (phases; its children: frequencies and directions)
            "phase_seed_entropy": [int(x) for x in np.atleast_1d(seed_seq.entropy)],
            "method": "JONSWAP + Jensen-Mansour-Olsen closed-form responses (deck_env.motion)",
        },
    )
    return MotionRecord(t, disp, vel, acc, meta), np.ascontiguousarray(out[:, -1])


# ------------------------------------------------------------------ the short-crested sea
@dataclasses.dataclass(frozen=True)
class _Sea:
    """A short-crested realization's components (wind sea then swell) and its drawn sea."""

    comps: WaveComponents
    draw: SeaDraw
    n_wind: int


def _check_sea(sea: str) -> str:
    if sea not in SEA_MODELS:
        raise ValueError(f"unknown sea {sea!r}; known: {SEA_MODELS}")
    return sea


def _short_crested_components(cond, hs, tp, heading_deg, gamma, spreading_s, n_components,
                              seed_seq, ranges, heading_fixed) -> _Sea:
    n = int(n_components)
    if n < 10:
        raise ValueError(f"n_components must be at least 10, got {n_components!r}")
    draw = draw_sea(np.random.default_rng(_child(seed_seq, _SEA_CHILD)),
                    cond.sea(), heading_deg, ranges, hs=hs, tp=tp,
                    gamma=gamma, heading_fixed=heading_fixed)
    if spreading_s is not None:
        draw = dataclasses.replace(draw, spreading_s_max=float(spreading_s))
    # Wind sea: the long-crested discretisation (same bins, jitter and phase streams), each
    # component with its own direction from Mitsuyasu's frequency-dependent cos-2s.
    omega_p = 2.0 * math.pi / draw.tp_s
    lo, hi = _BAND[0] * omega_p, _BAND[1] * omega_p
    d_omega = (hi - lo) / n
    jitter = np.random.default_rng(_child(seed_seq, _FREQUENCY_CHILD)).random(n)
    omega = lo + (np.arange(n) + jitter) * d_omega
    amplitude = np.sqrt(2.0 * jonswap(omega, draw.hs_m, draw.tp_s, draw.gamma) * d_omega)
    s_each = np.maximum(mitsuyasu_s(omega, omega_p, draw.spreading_s_max), 1e-2)
    beta = math.radians(draw.heading_deg) + sample_cos2s_directions_each(
        np.random.default_rng(_child(seed_seq, _DIRECTION_CHILD)), s_each)
    phase = np.random.default_rng(seed_seq).uniform(0.0, 2.0 * math.pi, n)
    parts = [(omega, amplitude, beta, phase)]
    if draw.swell_hs_m > 0:
        ns = max(10, n // 8)
        rng = np.random.default_rng(_child(seed_seq, _SWELL_CHILD))
        wp = 2.0 * math.pi / draw.swell_tp_s
        slo, shi = _SWELL_BAND[0] * wp, _SWELL_BAND[1] * wp
        dw = (shi - slo) / ns
        om = slo + (np.arange(ns) + rng.random(ns)) * dw
        amp = np.sqrt(2.0 * jonswap(om, draw.swell_hs_m, draw.swell_tp_s, draw.swell_gamma) * dw)
        s_sw = np.maximum(mitsuyasu_s(om, wp, draw.swell_spreading_s_max), 1e-2)
        be = math.radians(draw.swell_heading_deg) + sample_cos2s_directions_each(rng, s_sw)
        parts.append((om, amp, be, rng.uniform(0.0, 2.0 * math.pi, ns)))
    cat = [np.concatenate(x) for x in zip(*parts, strict=True)]
    return _Sea(WaveComponents(*cat), draw, n)


def _wander(draw: SeaDraw, seed_seq, t_end: float, n_tones: int = _WANDER_TONES):
    """Heading [rad] and speed [m/s] offsets as functions of time: sums of ``n_tones``
    sinusoids with random periods between a third and three times the time scale and random
    phases, scaled to the drawn RMS (smooth, zero-mean, stationary)."""
    rng = np.random.default_rng(_child(seed_seq, _WANDER_CHILD))
    T = draw.wander_timescale_s
    nu = 2.0 * math.pi / (T * np.exp(rng.uniform(math.log(1 / 3), math.log(3.0), (2, n_tones))))
    ph = rng.uniform(0.0, 2.0 * math.pi, (2, n_tones))
    amp = math.sqrt(2.0 / n_tones)
    sd = (math.radians(draw.wander_heading_sd_deg), draw.wander_speed_sd_kn * KNOT)

    def process(i):
        def f(t):
            t = np.asarray(t, dtype=np.float64)
            return sd[i] * amp * np.cos(np.multiply.outer(t, nu[i]) + ph[i]).sum(axis=-1)
        return f

    return process(0), process(1)


def _chunk_edges(n: int, fs: float) -> tuple[np.ndarray, int]:
    """Sample indices of the wander chunks' edges (first and last sample included) and the
    chunk length in samples."""
    m = max(2, int(round(_WANDER_CHUNK_S * fs)))
    edges = np.append(np.arange(0, n, m), n - 1)
    if edges[-1] == edges[-2]:
        edges = edges[:-1]
    return edges, m


def _sum_wandering(t, fs, sea: _Sea, keep, speed0, heading_w, speed_w, hull, zeta_eq):
    """Every output column over ``t`` for a ship whose heading and speed wander.

    Each wave component's encounter phase is ``omega t - k e.P(t) + phi``, with ``P`` the
    ship's track (integrated from the wandering heading and speed); its relative heading is
    ``beta - dpsi(t)``. Over chunks of ``_WANDER_CHUNK_S`` the phase is taken linear between
    its exact values at the chunk's ends (error below 0.02 rad for the wander's rates) and the
    responses linear between their values at the ends (velocity and acceleration include the
    responses' own rate of change), so every channel is continuous.
    """
    c = sea.comps
    omega, amp, beta, phase = c.omega[keep], c.amplitude[keep], c.beta[keep], c.phase[keep]
    k = omega**2 / G
    n = t.shape[0]
    edges, m = _chunk_edges(n, fs)
    tb = t[edges]
    # the ship's track, integrated finely (trapezoid) and read at the chunk edges
    tt = np.arange(0.0, t[-1] + _WANDER_STEP_S, _WANDER_STEP_S)
    psi = heading_w(tt)
    u = speed0 + speed_w(tt)
    vx, vy = u * np.cos(psi), u * np.sin(psi)
    px = np.concatenate([[0.0], np.cumsum(0.5 * (vx[1:] + vx[:-1]) * _WANDER_STEP_S)])
    py = np.concatenate([[0.0], np.cumsum(0.5 * (vy[1:] + vy[:-1]) * _WANDER_STEP_S)])
    bx, by = np.interp(tb, tt, px), np.interp(tb, tt, py)
    phi_b = (np.multiply.outer(tb, omega) - np.multiply.outer(bx, k * np.cos(beta))
             - np.multiply.outer(by, k * np.sin(beta)) + phase)  # (n_edges, N)
    n_ch = len(edges) - 1
    # the responses at every chunk edge in one call ((n_edges, N) arrays, speed per edge);
    # inside a chunk they are interpolated linearly, so the motion stays continuous
    H = transfer_functions(np.broadcast_to(omega, (tb.size, omega.size)),
                           beta[None, :] - heading_w(tb)[:, None],
                           (speed0 + speed_w(tb))[:, None], hull, zeta_eq)
    scale = [1.0 if d in ("surge", "sway", "heave") else 180.0 / math.pi for d in DOFS]
    resp_all = np.stack([scale[i] * H[d] for i, d in enumerate(DOFS)], axis=2)  # (n_e, N, 6)
    w_all = np.diff(phi_b, axis=0) / np.diff(tb)[:, None]  # mean encounter frequency per chunk
    n_out = 3 * len(DOFS) + 1
    out = np.empty((n, n_out), dtype=np.float64)
    N = omega.size
    sub = 16
    n_big = -(-(m + 1) // sub)
    fine_tau = np.arange(sub, dtype=np.float64) / fs
    coarse_tau = np.arange(n_big, dtype=np.float64) * (sub / fs)
    buf = np.empty((n_big * sub, 4 * N))
    coef = np.empty((4 * N, n_out))
    cols = np.empty((2, N, n_out), dtype=np.complex128)
    for j in range(n_ch):
        i0, i1 = int(edges[j]), int(edges[j + 1])
        span = i1 - i0 + (1 if j == n_ch - 1 else 0)  # the last chunk includes its end sample
        length = tb[j + 1] - tb[j]
        w_e = w_all[j][:, None]
        a = (amp * np.exp(1j * phi_b[j]))[:, None]
        h0, h1 = resp_all[j] * a, resp_all[j + 1] * a
        dh = (h1 - h0) / length  # d/dt of the interpolated response
        for e, h in enumerate((h0, h1)):  # displacement, velocity, acceleration at each end
            cols[e, :, 0:-1:3] = h
            cols[e, :, 1:-1:3] = 1j * w_e * h + dh
            cols[e, :, 2:-1:3] = -(w_e**2) * h + 2j * w_e * dh
        cols[0, :, -1], cols[1, :, -1] = a[:, 0], a[:, 0]
        # out(tau) = B(tau) @ C0 + (tau / length) B(tau) @ (C1 - C0)
        coef[:N], coef[N:2 * N] = cols[0].real, cols[0].imag
        diff = cols[1] - cols[0]
        coef[2 * N:3 * N], coef[3 * N:] = diff.real, diff.imag
        # [cos, -sin](w tau) with tau = coarse + fine: angle addition, trig on both grids only
        we = w_all[j]
        af, ac = np.multiply.outer(fine_tau, we), np.multiply.outer(coarse_tau, we)
        cf, sf, cc, sc = np.cos(af), np.sin(af), np.cos(ac), np.sin(ac)
        b3 = buf[:, :2 * N].reshape(n_big, sub, 2 * N)
        np.subtract(cc[:, None, :] * cf[None], sc[:, None, :] * sf[None], out=b3[:, :, :N])
        np.add(sc[:, None, :] * cf[None], cc[:, None, :] * sf[None], out=b3[:, :, N:])
        np.negative(b3[:, :, N:], out=b3[:, :, N:])
        frac = (np.arange(span, dtype=np.float64) / fs / length)[:, None]
        np.multiply(buf[:span, :2 * N], frac, out=buf[:span, 2 * N:])
        out[i0:i0 + span] = _fixed_order_product(buf[:span], coef)
    return out


def _roll_damping_eq(sea: _Sea, keep, speed, hull) -> float:
    """Stochastic linearisation of the hull's linear + quadratic roll damping at the mean
    heading and speed: the fixed point of ``zeta = zeta(sigma_rollrate(zeta))``."""
    c = sea.comps
    zeta = hull.roll_damping
    keep = keep & (c.omega - c.omega**2 / G * speed * np.cos(c.beta) > OMEGA_E_MIN)
    if hull.roll_damping_quadratic == 0 or not np.any(keep):
        return float(zeta)
    for _ in range(50):
        H = transfer_functions(c.omega[keep], c.beta[keep], speed, hull, zeta)
        sigma = math.sqrt(float(np.sum(np.abs(H["omega_e"] * H["roll"] * c.amplitude[keep]) ** 2)
                                / 2.0))
        new = min(equivalent_roll_damping(hull.roll_damping, hull.roll_damping_quadratic,
                                          sigma, hull.roll_omega), 0.9)
        if abs(new - zeta) < 1e-10:
            return float(new)
        zeta = new
    return float(zeta)


def _build_short_crested(
    condition, realization, duration, fs, hull, speed_kn, heading_deg, seed, hs, tp, gamma,
    spreading_s, n_components, ranges,
):
    heading_fixed = heading_deg is not None
    cond, ss, speed_kn, heading_deg, _, _ = _resolve(condition, hull, speed_kn, heading_deg, hs,
                                                     tp)
    ranges = SeaRanges() if ranges is None else ranges
    if not isinstance(ranges, SeaRanges):
        raise ValueError(f"sea_ranges must be a SeaRanges, got {type(ranges).__name__}")
    hull_obj = get_hull(hull)
    seed_seq = _seed_sequence(cond.name, realization, seed)
    sea = _short_crested_components(cond, hs, tp, heading_deg, gamma, spreading_s,
                                    n_components, seed_seq, ranges, heading_fixed)
    t = _time_vector(duration, fs)
    speed0 = speed_kn * KNOT
    heading_w, speed_w = _wander(sea.draw, seed_seq, float(t[-1]))
    # exclusion: a component whose encounter frequency falls below OMEGA_E_MIN anywhere on the
    # record (every 2 s and at every chunk edge) is left out for the whole record
    tq = np.union1d(np.arange(0.0, t[-1] + 2.0, 2.0), t[_chunk_edges(t.shape[0], fs)[0]])
    c = sea.comps
    k = c.omega**2 / G
    rel = c.beta[None, :] - heading_w(tq)[:, None]
    u = speed0 + speed_w(tq)
    omega_e_min = (c.omega[None, :] - k[None, :] * u[:, None] * np.cos(rel)).min(axis=0)
    keep = omega_e_min > OMEGA_E_MIN
    excluded = _excluded_energy(c, keep, speed_kn, heading_deg)
    zeta_eq = _roll_damping_eq(sea, keep, speed0, hull_obj)
    out = _sum_wandering(t, fs, sea, keep, speed0, heading_w, speed_w, hull_obj, zeta_eq)
    disp = {d: out[:, 3 * i] for i, d in enumerate(DOFS)}
    vel = {d: out[:, 3 * i + 1] for i, d in enumerate(DOFS)}
    acc = {d: out[:, 3 * i + 2] for i, d in enumerate(DOFS)}
    drawn = sea.draw.as_metadata()
    meta = MotionMetadata(
        source="synthetic-scone-like",
        condition=cond.name,
        realization=int(realization),
        sea_state=ss.number,
        heading_deg=drawn["heading_deg"],
        speed_kn=speed_kn,
        hull=hull_obj.name,
        extra={
            "sea": "short-crested",
            **drawn,
            "n_components": int(n_components),
            "n_swell_components": int(c.omega.size - sea.n_wind),
            "n_components_used": int(keep.sum()),
            "excluded_energy_fraction": excluded,
            "roll_damping_equivalent": zeta_eq,
            "seed": None if seed is None else int(seed),
            "phase_seed_entropy": [int(x) for x in np.atleast_1d(seed_seq.entropy)],
            "method": ("short-crested JONSWAP wind sea (Mitsuyasu cos-2s) + swell, heading and "
                       "speed wander, stochastically linearised roll damping; "
                       "Jensen-Mansour-Olsen closed-form responses (deck_env.motion)"),
        },
    )
    return MotionRecord(t, disp, vel, acc, meta), np.ascontiguousarray(out[:, -1])


def synthesize(
    condition: str = "moderate",
    realization: int = 0,
    duration: float = 1800.0,
    fs: float = 20.0,
    hull: str | Hull = "ddg51",
    speed_kn: float | None = None,
    heading_deg: float | None = None,
    seed: int | None = None,
    *,
    hs: float | None = None,
    tp: float | None = None,
    gamma: float | None = None,
    spreading_s: float | None = None,
    n_components: int = 400,
    return_elevation: bool = False,
    sea: str = DEFAULT_SEA,
    sea_ranges: SeaRanges | None = None,
) -> MotionRecord | tuple[MotionRecord, np.ndarray]:
    """A SCONE-like six-DOF record (see the module docstring for the physics and seeding).

    ``sea`` is the sea model (:data:`SEA_MODELS`):

    - ``"short-crested"`` (default): each realization draws its own sea from ``sea_ranges``
      (:class:`deck_env.motion.seas.SeaRanges`; its docstring gives every range and source): a
      directional JONSWAP wind sea (Mitsuyasu's frequency-dependent cos-2s, each component its
      own direction) and a swell from another direction; the ship's heading and speed wander
      slowly along the record; roll damping is linear + quadratic, stochastically linearised
      (:func:`deck_env.motion.response.equivalent_roll_damping`). ``hs``, ``tp``, ``gamma``
      and ``heading_deg`` fix the wind sea's values instead of drawing them; ``spreading_s``
      fixes its peak spreading ``s_max``. The drawn values are in ``metadata.extra``.
    - ``"long-crested"``: the first model, bit for bit: one heading for every component (cos-2s
      directions only with ``spreading_s``), the Bales mean Hs and most probable Tp for every
      realization (``gamma`` 3.3 unless given), constant heading and speed, linear roll damping.

    ``condition`` is one of the hull's conditions (:func:`conditions_for`: the carrier's
    :data:`CARRIER_CONDITIONS` for ``"cvn"``, else :data:`CONDITIONS`); ``speed_kn`` overrides the
    condition's speed. With ``return_elevation=True`` also returns the wave elevation at the CG [m]
    (of the components used) as a second value.

    The record holds ``floor(duration * fs) + 1`` samples at ``t = i / fs`` (both ends included:
    36001 for the defaults). ``seed`` (a non-negative int) replaces the seed derived from
    ``(condition, realization)``; ``realization`` is then only a label in the metadata. Any
    non-negative ``realization`` is accepted (the env's splits use 0-14,
    :data:`deck_env.records.SPLITS`).
    """
    if _check_sea(sea) == "long-crested":
        if sea_ranges is not None:
            raise ValueError('sea_ranges applies to sea="short-crested" only')
        rec, elev = _build(
            condition, realization, duration, fs, hull, speed_kn, heading_deg, seed, hs, tp,
            3.3 if gamma is None else gamma, spreading_s, n_components,
        )
    else:
        rec, elev = _build_short_crested(
            condition, realization, duration, fs, hull, speed_kn, heading_deg, seed, hs, tp,
            gamma, spreading_s, n_components, sea_ranges,
        )
    return (rec, elev) if return_elevation else rec


def wave_elevation(condition: str = "moderate", realization: int = 0, **kw: Any) -> np.ndarray:
    """The wave elevation at the CG [m] matching ``synthesize(condition, realization, **kw)``."""
    return synthesize(condition, realization, return_elevation=True, **kw)[1]


_SET_CACHE: dict[tuple, MotionRecord] = {}


def _cache_key(condition, realization, kw) -> tuple:
    items = []
    for k, v in sorted(kw.items()):
        if isinstance(v, Hull):
            v = ("Hull", dataclasses.astuple(v))
        items.append((k, v))
    return (condition, int(realization), tuple(items))


def scone_like_set(
    conditions: Iterable[str] = CONDITION_NAMES,
    realizations: Iterable[int] = range(5),
    progress: bool | None = None,
    store: Callable[[str, int, Callable[[], MotionRecord]], MotionRecord] | None = None,
    **kw: Any,
) -> list[MotionRecord]:
    """Records for every ``(condition, realization)``, condition-major; memoised in memory.

    The environment's default record set, one split per group of realizations
    (``deck_env.records.SPLITS``: "train" = 0-2, "validation" = 5, 6, 11-14, "test" = 3, 4,
    7-10, "all" = 0-14);
    the default ``realizations`` are SCONE's five, 0-4. ``kw`` are passed to :func:`synthesize`
    (not ``return_elevation``; ``sea="long-crested"`` gives the first model's set). A tqdm
    progress bar shows when ``progress`` is True, or when None
    and stderr is a terminal. ``store(condition, realization, make)``: how a record missing
    from memory is obtained (default ``make()``, which synthesises it; the env passes a disk
    cache, :func:`deck_env.records.records_for_split`).
    """
    if "return_elevation" in kw:
        raise ValueError("scone_like_set returns records only; do not pass return_elevation")
    if isinstance(conditions, str):
        conditions = (conditions,)
    conditions = tuple(conditions)
    realizations = tuple(int(r) for r in realizations)
    for c in conditions:
        _get_condition(c, kw.get("hull", "ddg51"))
    pairs = [(c, r) for c in conditions for r in realizations]
    cacheable = not pairs or _safe_key(pairs[0], kw) is not None  # unhashable kw: no caching
    todo = [p for p in pairs if not cacheable or _safe_key(p, kw) not in _SET_CACHE]
    if progress is None:
        progress = len(todo) > 1 and sys.stderr.isatty()
    made = {}
    for c, r in _progress(todo, progress):
        def make(c: str = c, r: int = r) -> MotionRecord:
            return synthesize(c, r, **kw)

        made[(c, r)] = make() if store is None else store(c, r, make)
        if cacheable:
            _SET_CACHE[_safe_key((c, r), kw)] = made[(c, r)]
    return [made[p] if p in made else _SET_CACHE[_safe_key(p, kw)] for p in pairs]


def _progress(items: list, enabled: bool):
    if not (items and enabled):
        return items
    from tqdm.auto import tqdm

    return tqdm(items, desc="synthesising records", unit="record")


def _safe_key(pair, kw) -> tuple | None:
    key = _cache_key(pair[0], pair[1], kw)
    try:
        hash(key)
    except TypeError:
        return None
    return key


def clear_cache() -> None:
    """Forget the records memoised by :func:`scone_like_set`."""
    _SET_CACHE.clear()
