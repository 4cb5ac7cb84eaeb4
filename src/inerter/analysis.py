"""Analysis of runs: equivalent inertance, reachability, per-cycle energy accounting."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ._errors import InerterValueError
from .comfort import comfort_measures, comfort_phrase, weight, weighting_response  # noqa: F401

__all__ = [
    "MASK_FRACTION",
    "equivalent_inertance",
    "cycle_slices",
    "cycle_inertance",
    "energy_split",
    "analytic_reachable_fraction",
    "frequency_response",
    "transfer_function",
    "harmonic_amplitude",
    "stepped_sine",
]

#: b' = F/Δa is masked where ``|Δa|`` is below this fraction of its peak over the run.
MASK_FRACTION = 0.05


def equivalent_inertance(force, rel_acc, *, mask_fraction: float = MASK_FRACTION):
    """Instantaneous equivalent inertance ``b' = F/Δa`` [kg] (paper eq. 6).

    The ratio is undefined where the relative acceleration crosses zero; samples with
    ``|Δa| < mask_fraction · max|Δa|`` are NaN.

    Examples
    --------
    >>> import numpy as np
    >>> b = equivalent_inertance(np.array([300.0, 1.0, -600.0]), np.array([0.1, 1e-5, -0.2]))
    >>> [None if np.isnan(v) else round(float(v)) for v in b]
    [3000, None, 3000]
    """
    force = np.asarray(force, dtype=float)
    rel_acc = np.asarray(rel_acc, dtype=float)
    peak = np.max(np.abs(rel_acc)) if rel_acc.size else 0.0
    out = np.full(force.shape, np.nan)
    ok = np.abs(rel_acc) >= mask_fraction * peak
    ok &= rel_acc != 0
    out[ok] = force[ok] / rel_acc[ok]
    return out


def cycle_slices(time, frequency: float):
    """Index slices of the whole excitation cycles ``[k/f, (k+1)/f)`` within ``time``."""
    if not frequency > 0:
        raise InerterValueError(f"`frequency` must be positive, got {frequency!r}.")
    time = np.asarray(time)
    period = 1.0 / frequency
    n = int(math.floor((time[-1] - time[0]) / period + 1e-9))
    out = []
    for k in range(n):
        lo = time[0] + k * period
        i0 = int(np.searchsorted(time, lo - 1e-9))
        i1 = int(np.searchsorted(time, lo + period - 1e-9))
        out.append(slice(i0, i1))
    return out


def cycle_inertance(time, force, rel_acc, frequency: float) -> np.ndarray:
    """Least-squares inertance of each cycle, ``argmin_b Σ (F − b·Δa)²`` [kg].

    Over a whole cycle of a sine the Coulomb and viscous parts are orthogonal to Δa, so
    this is the inerter part of the force.
    """
    force = np.asarray(force, dtype=float)
    rel_acc = np.asarray(rel_acc, dtype=float)
    out = []
    for s in cycle_slices(time, frequency):
        a = rel_acc[s]
        den = float(a @ a)
        out.append(float(force[s] @ a) / den if den > 0 else float("nan"))
    return np.array(out)


def energy_split(time, force, rel_vel, frequency: float | None = None) -> dict:
    """Energy an element absorbs and supplies [J] (trapezoidal in time).

    ``force`` is its tension and ``rel_vel`` the relative velocity of its ends, so
    ``P = F·Δv`` is the power it absorbs (≥ 0 for a dissipative element).  Returns
    totals, or per-cycle arrays when ``frequency`` is given, plus the peak supplied
    power [W].
    """
    t = np.asarray(time, dtype=float)
    p = np.asarray(force, dtype=float) * np.asarray(rel_vel, dtype=float)

    def part(s):
        pp = p[s]
        tt = t[s]
        if pp.size < 2:
            return 0.0, 0.0, 0.0
        absorbed = float(np.trapezoid(np.clip(pp, 0, None), tt))
        supplied = float(np.trapezoid(np.clip(-pp, 0, None), tt))
        return absorbed, supplied, float(max(0.0, -pp.min()))

    if frequency is None:
        a, s_, pk = part(slice(None))
        return {"absorbed_J": a, "supplied_J": s_, "net_absorbed_J": a - s_, "peak_supplied_W": pk}
    rows = [part(s) for s in cycle_slices(t, frequency)]
    arr = np.array(rows).reshape(-1, 3)
    return {"absorbed_J": arr[:, 0], "supplied_J": arr[:, 1],
            "net_absorbed_J": arr[:, 0] - arr[:, 1], "peak_supplied_W": arr[:, 2]}


def analytic_reachable_fraction(target: float, inertance: float, friction: float,
                                amplitude: float, frequency: float, f_max: float) -> float:
    """Fraction of a sine cycle in which a dissipative MR force can add exactly what an
    inertance ``target`` needs beyond the device's own ``inertance`` and ``friction``.

    With ``x = A sin θ`` the extra force needed along the velocity is
    ``−(b* − b)·Aω²·sin θ·sgn(cos θ) − f``; it must lie in ``(0, F_max]``.  That happens
    in the two quarter-cycles where the sign is right, for
    ``f < |b* − b|·Aω²·|sin θ| ≤ f + F_max``, a fraction
    ``(arcsin min(1, (f+F_max)/D) − arcsin min(1, f/D)) / π`` with ``D = |b* − b|·Aω²``.

    Examples
    --------
    >>> round(analytic_reachable_fraction(3000, 600, 0, 0.02, 1.0, 1e9), 3)  # half a cycle
    0.5
    """
    D = abs(target - inertance) * amplitude * (2 * math.pi * frequency) ** 2
    if D == 0:
        return 0.0
    hi = math.asin(min(1.0, (friction + f_max) / D))
    lo = math.asin(min(1.0, friction / D))
    return (hi - lo) / math.pi


# --------------------------------------------------------------------------- frequency domain
def _linear_parts(network, friction: str, amplitude: float | None, frequency: float | None):
    """Mass, damping and stiffness matrices of the linear part of a network.

    ``friction="remove"`` drops friction elements; ``"equivalent"`` replaces each by the
    viscous damper dissipating the same energy per cycle of a harmonic motion of relative
    amplitude ``amplitude`` at ``frequency``, ``c_eq = 4F/(π ω X)`` (describing function).
    Force elements (actuators) are dropped.
    """
    from .engine.compile import compile_network
    from .network import Friction

    if friction not in ("remove", "equivalent"):
        raise InerterValueError(f"`friction` must be 'remove' or 'equivalent', got {friction!r}.")
    sysc = compile_network(network)
    C = sysc.C.copy()
    if friction == "equivalent":
        if not (amplitude and amplitude > 0 and frequency and frequency > 0):
            raise InerterValueError("`friction='equivalent'` needs a positive relative `amplitude` "
                                    "[m] and `frequency` [Hz].")
        idx = {n: k for k, n in enumerate(sysc.coords)}
        for el in network.elements_of(Friction):
            g = np.zeros(len(sysc.coords))
            if el.i in idx:
                g[idx[el.i]] += 1
            if el.j in idx:
                g[idx[el.j]] -= 1
            c_eq = 4 * el.bound / (math.pi * 2 * math.pi * frequency * amplitude)
            C += c_eq * np.outer(g, g)
    return sysc, sysc.M, C, sysc.K


def _driven_input(sysc, input):
    """``input``, checked to be a driven node of the compiled network (default: its only
    one)."""
    if input is None:
        if len(sysc.driven) != 1:
            raise InerterValueError(f"give `input`: the network has driven nodes {list(sysc.driven)}.")
        return sysc.driven[0]
    if input not in sysc.driven:
        raise InerterValueError(f"`input` {input!r} is not a driven node.")
    return input


def frequency_response(network, frequency, *, output: str, input: str | None = None,
                       friction: str = "remove", amplitude: float | None = None,
                       equivalent_frequency: float | None = None):
    """Complex displacement transfer ``X_output / X_input`` at ``frequency`` [Hz].

    ``input`` is a driven node (default: the only one).  Equal to the acceleration
    transmissibility ``A_output/A_input`` (both sides carry the same ``(iω)²``).
    Friction elements are removed or linearised (see :func:`_linear_parts`); with
    ``friction="equivalent"`` and no ``equivalent_frequency``, each frequency uses its own
    ``c_eq``.

    Examples
    --------
    >>> from inerter.systems import IsolatorSetup, isolator_network
    >>> net = isolator_network(IsolatorSetup(device="none"))
    >>> H = frequency_response(net, [1.0], output="payload")
    >>> round(float(abs(H[0])), 3)
    2.539
    """
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    if np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise InerterValueError("`frequency` values must be finite and positive.")
    if friction == "equivalent" and equivalent_frequency is None:
        return np.array([frequency_response(network, [fi], output=output, input=input,
                                            friction=friction, amplitude=amplitude,
                                            equivalent_frequency=fi)[0] for fi in f])
    sysc, M, C, K = _linear_parts(network, friction, amplitude, equivalent_frequency)
    nf = sysc.n_free
    p = nf + sysc.driven.index(_driven_input(sysc, input))
    if output == input:
        return np.ones(f.size, dtype=complex)
    if output not in sysc.free:
        raise InerterValueError(f"`output` {output!r} is not a free node.")
    o = sysc.free.index(output)
    out = np.empty(f.size, dtype=complex)
    block = max(1, (1 << 21) // max(1, nf * nf))  # (stacked solves, bounded memory)
    for i in range(0, f.size, block):
        s = (2j * math.pi * f[i:i + block])[:, None, None]
        Z = M[None] * s * s + C[None] * s + K[None]
        x = np.linalg.solve(Z[:, :nf, :nf], -Z[:, :nf, p:p + 1])
        out[i:i + block] = x[:, o, 0]
    return out


def transfer_function(network, *, output: str, input: str | None = None,
                      friction: str = "remove", amplitude: float | None = None,
                      frequency: float | None = None):
    """The linear part as a :class:`control.TransferFunction` ``X_output(s)/X_input(s)``.

    Built from the state-space form of ``M ẍ + C ẋ + K x = −(M_p s² + C_p s + K_p) x_p``
    (the inerter ↔ capacitor analogy: an inerter is a mass matrix entry between two
    nodes).  Needs a positive-definite free mass matrix (every free node has inertance).
    """
    import control

    sysc, M, C, K = _linear_parts(network, friction, amplitude, frequency)
    nf = sysc.n_free
    if input is None:
        input = sysc.driven[0] if len(sysc.driven) == 1 else None
    if input not in sysc.driven:
        raise InerterValueError(f"`input` {input!r} is not a driven node.")
    if output not in sysc.free:
        raise InerterValueError(f"`output` {output!r} is not a free node.")
    p = nf + sysc.driven.index(input)
    Mi = np.linalg.inv(M[:nf, :nf])
    mp, cp, kp = M[:nf, p], C[:nf, p], K[:nf, p]
    # x = z + Mi mp-term: remove the s^2 feedthrough with z = x + Mi mp x_p
    A = np.block([[np.zeros((nf, nf)), np.eye(nf)],
                  [-Mi @ K[:nf, :nf], -Mi @ C[:nf, :nf]]])
    # with q = x + Mi mp u:  M q'' + C q' + K q = (C Mi mp - cp) u' + (K Mi mp - kp) u
    e = Mi @ mp
    b1 = Mi @ (C[:nf, :nf] @ e - cp)
    b0 = Mi @ (K[:nf, :nf] @ e - kp)
    # first-order form with input derivative: state w = [q, q' - b1 u]
    B = np.concatenate([b1, b0 - Mi @ C[:nf, :nf] @ b1])
    Cm = np.zeros((1, 2 * nf))
    Cm[0, sysc.free.index(output)] = 1.0
    D = np.array([[-e[sysc.free.index(output)]]])
    return control.ss2tf(control.ss(A, B.reshape(-1, 1), Cm, D))


def harmonic_amplitude(time, signal, frequency: float) -> complex:
    """Complex amplitude of the ``frequency`` component of ``signal`` (least squares
    on whole periods): ``signal ≈ Re(A e^{iωt}) + mean``."""
    t = np.asarray(time, dtype=float)
    y = np.asarray(signal, dtype=float)
    w = 2 * math.pi * frequency
    B = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(B, y, rcond=None)
    return complex(c[0], -c[1])


def stepped_sine(make_network, frequencies, *, output: str, input: str,
                 settle_cycles: int = 10, measure_cycles: int = 4, min_settle: float = 5.0,
                 dt: float = 1e-3, progress=None):
    """Measured transmissibility of a (nonlinear) network by stepped-sine simulation.

    ``make_network(f)`` returns the network driven at ``f`` [Hz].  Each run settles for
    ``max(min_settle, settle_cycles/f)`` seconds, then the fundamental of the output and
    input accelerations over ``measure_cycles`` whole periods gives the complex ratio.
    """
    from .engine.core import simulate

    out = []
    for k, f in enumerate(np.asarray(frequencies, dtype=float)):
        period = 1.0 / f
        settle = max(min_settle, settle_cycles * period)
        n_settle = int(math.ceil(settle / period))
        duration = (n_settle + measure_cycles) * period
        n = int(math.ceil(duration / dt))
        res = simulate(make_network(f), duration=n * dt, dt=dt)
        t = res.time
        m = (t >= t[-1] - measure_cycles * period + 0.5 * dt)
        ao = harmonic_amplitude(t[m], res.node(output)[2][m], f)
        ai = harmonic_amplitude(t[m], res.node(input)[2][m], f)
        out.append(ao / ai)
        if progress:
            progress(k + 1)
    return np.array(out)


#: relative difference below which two currents' transmissibilities are the same to the
#: envelope (the least current of them is reported)
ENVELOPE_TIE = 1e-9


def semi_active_envelope(frequencies, currents=None, *, mass: float = 557.0,
                         stiffness: float = 22000.0, damping: float = 1500.0,
                         amplitude: float = 0.05, device=None, friction: float | None = None,
                         inertance: float | None = None, settle: float = 15.0,
                         cycles: int = 2, dt: float = 1e-3, engine: str = "batch",
                         progress=None) -> dict:
    """The SDOF isolator's transmissibility with the SAI at each fixed current, and the
    semi-active envelope: the best of them at each frequency.

    The SAI is the ideal model (eq. 6) of ``device`` (default the prototype): inertance
    b, the Coulomb bound ``friction + F_MR(I)`` (``friction`` default the device's) and
    its off-state viscous term.  Every (frequency, current) pair is one run of the
    batched exact kernel (:func:`~inerter.engine.core.steady_cycle`), measured over
    ``cycles`` whole periods after ``settle`` seconds: the transmissibility is the RMS
    of the payload's absolute acceleration (the force on it over its mass) over the
    base's, ``rms(a_p) / (A ω² / √2)``; its peak version is beside it.

    ``engine="single"`` runs each pair as its own :func:`~inerter.engine.core.simulate`
    (exact method) and measures the sampled acceleration (trapezoidal RMS over the
    window): the same runs without the batched kernel's compilation, for a few hundred
    points; it agrees with ``"batch"`` to the sampling's O(dt) at the stick/slip kinks.
    ``progress(k)`` is told after each frequency (``"single"``).

    Returns a dict of arrays: ``frequency_Hz``, ``current_A``, ``rms`` and ``peak``
    (frequencies × currents), ``envelope`` (the least ``rms`` per frequency),
    ``envelope_current_A`` (the current that gives it; of currents within
    :data:`ENVELOPE_TIE` of it, the least), ``conventional`` (the isolator
    without the device: its linear transmissibility) and ``helps`` (where the envelope is
    below the conventional system).
    """
    from .device import PROTOTYPE
    from .engine.core import steady_cycle
    from .systems import IsolatorSetup, SAIModel, isolator_network

    dev = device if device is not None else PROTOTYPE
    f = np.atleast_1d(np.asarray(frequencies, dtype=float))
    cur = np.linspace(0.0, dev.coil.max_current, 11) if currents is None else \
        np.atleast_1d(np.asarray(currents, dtype=float))
    if f.size < 1 or np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise InerterValueError("`frequencies` must be finite and positive.")
    if cur.size < 1 or np.any(~np.isfinite(cur)) or np.any(cur < 0) or \
            np.any(cur > dev.coil.max_current):
        raise InerterValueError(f"`currents` must be in [0, {dev.coil.max_current:g}] A.")
    base = SAIModel.from_device(dev, current=0.0, model="ideal")
    fr = base.friction if friction is None else float(friction)
    sai = SAIModel(inertance=base.inertance if inertance is None else float(inertance),
                   friction=fr, mr_force=0.0, viscous=base.viscous, model="ideal")
    net = isolator_network(IsolatorSetup(mass=mass, stiffness=stiffness, damping=damping,
                                         amplitude=amplitude, frequency=1.0, device="sai",
                                         sai=sai))
    if engine not in ("batch", "single"):
        raise InerterValueError(f"`engine` must be 'batch' or 'single', got {engine!r}.")
    F, C = np.meshgrid(f, cur, indexing="ij")
    bounds = fr + np.asarray(dev.field_force(C.ravel()), dtype=float)
    window = cycles / F.ravel()
    duration = float(np.ceil((settle + window.max()) / dt) * dt)
    acc = amplitude * (2 * math.pi * F) ** 2
    if engine == "batch":
        out = steady_cycle(net, duration=duration, dt=dt, window=window, force_at="payload",
                           reference="payload", vary={"base.frequency": F.ravel(),
                                                      "sai.friction.bound": bounds})
        if np.any(out.failed):
            raise InerterValueError(f"{int(np.sum(out.failed))} runs of the envelope failed: "
                                    f"{out.messages[int(np.flatnonzero(out.failed)[0])]}.")
        a_rms = out.rms_force_N.reshape(F.shape) / mass
        a_peak = out.peak_force_N.reshape(F.shape) / mass
    else:
        def make(fk, bound):
            return isolator_network(IsolatorSetup(
                mass=mass, stiffness=stiffness, damping=damping, amplitude=amplitude,
                frequency=fk, device="sai", sai=replace(sai, mr_force=bound - fr)))

        a_rms, a_peak = _envelope_single(make, F, bounds.reshape(F.shape),
                                         window.reshape(F.shape), duration, dt, progress)
    rms = a_rms / (acc / math.sqrt(2.0))
    peak = a_peak / acc
    # the least current among those within round-off of the least RMS (below resonance
    # every current may lock the device and give 1 to round-off: then 0 A is the answer,
    # not whichever current round-off favours)
    tie = rms <= np.min(rms, axis=1, keepdims=True) * (1.0 + ENVELOPE_TIE)
    best = np.argmin(np.where(tie, cur[None, :], np.inf), axis=1)
    env = rms[np.arange(f.size), best]
    conv = np.abs(frequency_response(
        isolator_network(IsolatorSetup(mass=mass, stiffness=stiffness, damping=damping,
                                       amplitude=amplitude, frequency=1.0, device="none")),
        f, output="payload"))
    return {"frequency_Hz": f, "current_A": cur, "rms": rms, "peak": peak, "envelope": env,
            "envelope_current_A": cur[best], "conventional": conv, "helps": env < conv}


def helps_bands(frequency, helps) -> list:
    """The contiguous frequency bands ``[(lo, hi), ...]`` [Hz] where ``helps`` is true
    (e.g. :func:`semi_active_envelope`'s ``helps``), each from its first to its last
    grid point."""
    f = np.asarray(frequency, dtype=float)
    h = np.asarray(helps, dtype=bool)
    out, start = [], None
    for k in range(f.size):
        if h[k] and start is None:
            start = k
        if start is not None and (k == f.size - 1 or not h[k + 1]):
            out.append((float(f[start]), float(f[k])))
            start = None
    return out


def _envelope_single(make, F, bounds, window, duration, dt, progress):
    """RMS and peak payload acceleration of each (frequency, bound) run, one
    :func:`simulate` each (see :func:`semi_active_envelope`)."""
    from .engine.core import simulate

    a_rms, a_peak = np.empty(F.shape), np.empty(F.shape)
    for i in range(F.shape[0]):
        for j in range(F.shape[1]):
            res = simulate(make(float(F[i, j]), float(bounds[i, j])), duration=duration,
                           dt=dt, method="exact")
            t, a = res.time, res.node("payload")[2]
            m = t >= t[-1] - window[i, j] - 0.5 * dt
            a_rms[i, j] = math.sqrt(np.trapezoid(a[m] ** 2, t[m]) / (t[m][-1] - t[m][0]))
            a_peak[i, j] = float(np.max(np.abs(a[m])))
        if progress:
            progress(i + 1)
    return a_rms, a_peak


def dynamic_stiffness(network, frequency, *, input: str | None = None,
                      friction: str = "remove") -> np.ndarray:
    """Complex dynamic stiffness ``F/X`` [N/m] of ``network`` seen from its driven node
    ``input`` (default: the only one) at ``frequency`` [Hz]: the force the driver must
    apply per unit displacement amplitude, with every other driven node held.  For a
    device between a driven node and the ground (the rig), the force at the ground.

    ``friction="remove"``: the Coulomb elements slip without force (the SAI's
    inerter in series with the screw: a mode at ``√(k_s/b)/2π``); ``"stuck"``: they are
    rigid (a penalty stiffness 1e9 × the largest stiffness or inertance term, so the
    result is exact to about 1e-9 relative; the screw alone).
    """
    from .engine.compile import _incidence, compile_network
    from .network import Friction

    if friction not in ("remove", "stuck"):
        raise InerterValueError(f"`friction` must be 'remove' or 'stuck', got {friction!r}.")
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    if np.any(f <= 0) or not np.all(np.isfinite(f)):
        raise InerterValueError("`frequency` values must be finite and positive.")
    sysc = compile_network(network)
    input = _driven_input(sysc, input)
    M, C, K = sysc.M, sysc.C, sysc.K
    nf = sysc.n_free
    idx = {n: k for k, n in enumerate(sysc.coords)}
    stuck = ([_incidence(el, idx, len(sysc.coords)) for el in network.elements_of(Friction)]
             if friction == "stuck" else [])
    out = np.empty(f.size, dtype=complex)
    for k_, fk in enumerate(f):
        w = 2 * math.pi * fk
        Kk = K
        if friction == "stuck":
            pen = 1e9 * max(np.max(np.abs(K)), np.max(np.abs(M)) * w * w, np.max(np.abs(C)) * w)
            for g in stuck:
                Kk = Kk + pen * np.outer(g, g)
        Z = -M * w * w + 1j * w * C + Kk
        p = nf + sysc.driven.index(input)
        x = np.zeros(len(sysc.coords), dtype=complex)
        x[p] = 1.0
        if nf:
            x[:nf] = np.linalg.solve(Z[:nf, :nf], -Z[:nf, p])
        out[k_] = (Z @ x)[p]
    return out
