"""Stick or slip: the Coulomb rule at an event, shared by both methods.

A friction group ``e`` (parallel friction elements act as one) has relative velocity
``w_e``, force ``phi_e`` and bound ``F_e >= 0``; its force lies in ``F_e·Sign(w_e)``,
set-valued at ``w_e = 0`` (Filippov).  Its mode is ``+1``/``-1`` (slipping with that
sign) or ``0`` (sticking: ``w_e = 0`` is held as a constraint and ``phi_e`` solved from
it).  At an event, or at a segment start (the bounds may have changed), the modes are
settled so:

1. **Candidates.**  A group with a zero bound carries no force whatever its mode: it
   slips, in the direction of its velocity (:func:`settle`).  A group that sticks, or
   whose relative velocity has reached zero or reversed, is a candidate (the set ``Z``).
   A *kinematic* group (between prescribed nodes only; the Runge-Kutta method alone takes
   them) just follows the sign of its prescribed velocity (:func:`kinematic_mode`).
2. **Projection.**  The candidates' relative velocities are set to exactly zero by the
   correction of the free velocities of least kinetic energy,
   ``v -= M^-1 G_Z (G_Z' M^-1 G_Z)^-1 w_Z`` (:func:`project`), so that a sticking group
   starts exactly at rest.
3. **Enumeration.**  Every assignment stick / slip + / slip - of ``Z`` is tried in a
   fixed order (:func:`assign`, digit 0 stick, 1 slip +, 2 slip -) until one is
   consistent: a sticking group's force strictly inside its bound, a slipping one
   accelerating along its own direction (:func:`stick_violation`,
   :func:`slip_violation`).  This is the box-constrained linear complementarity problem of
   Coulomb friction, solved exactly; its solution is unique when the Delassus matrix
   ``G' M^-1 G`` is positive definite.  When none is consistent (redundant groups), the
   least violating assignment is taken and the run reports ``STATUS_LCP``.

What differs between the methods is only how a candidate's forces and accelerations are
evaluated (a right-hand side of the Runge-Kutta kernel, or the linear rows of a mode
slot of the exact one); the rule itself is here, once.
"""
from __future__ import annotations

import numpy as np

from ._jit import njit
from ._linalg import small_inverse

__all__ = ["CANDIDATE", "assign", "kinematic_mode", "n_assignments", "project", "settle",
           "slip_violation", "stick_violation"]

CANDIDATE = 2  # (not a mode: what settle returns for a member of Z)


@njit(inline="always")
def settle(w, me, bound):
    """The new mode of a (non-kinematic) group with relative velocity ``w``, mode ``me``
    and ``bound``: a zero bound slips (along ``w``, ``+1`` at rest), a sticking or
    reversed group is a ``CANDIDATE``, any other keeps its mode."""
    if bound <= 0.0:
        return -1 if w < 0.0 else 1
    if me == 0 or me * w <= 0.0:
        return CANDIDATE
    return me


@njit(inline="always")
def kinematic_mode(w, me, wd):
    """The mode of a kinematic group (its velocity ``w`` is prescribed; ``wd`` its
    acceleration): it follows the sign of ``w``, at rest that of ``wd``."""
    if me == 0 or me * w <= 0.0:
        if w > 0.0:
            return 1
        if w < 0.0:
            return -1
        return 1 if wd > 0.0 else (-1 if wd < 0.0 else 0)
    return me


@njit(linked=True)
def project(DEL, MINVG, Z, nZ, wz, v, off, nf):
    """Set the relative velocities ``wz`` of the candidates ``Z[:nZ]`` to zero: the free
    velocities ``v[off:off + nf]`` minus ``M^-1 G_Z λ``, ``λ = (G_Z' M^-1 G_Z)^-1 w_Z``
    (nothing when that Delassus block is singular).  One candidate needs no work
    arrays: ``λ = w / D_ee``, bitwise :func:`small_inverse`'s."""
    if nZ == 1:
        e = Z[0]
        dee = DEL[e, e]
        if dee != 0.0:
            lam = (1.0 / dee) * wz[0]
            for i in range(nf):
                v[off + i] -= MINVG[i, e] * lam
        return
    AZ = np.empty((nZ, nZ))
    for a in range(nZ):
        for b in range(nZ):
            AZ[a, b] = DEL[Z[a], Z[b]]
    AZi = np.empty((nZ, nZ))
    if small_inverse(AZ, nZ, AZi):
        for a in range(nZ):
            lam = 0.0
            for b in range(nZ):
                lam += AZi[a, b] * wz[b]
            for i in range(nf):
                v[off + i] -= MINVG[i, Z[a]] * lam


@njit(inline="always")
def n_assignments(nZ):
    """``3^nZ``: the stick/slip assignments of ``nZ`` candidates."""
    n = 1
    for _ in range(nZ):
        n *= 3
    return n


@njit(inline="always")
def assign(code, Z, nZ, modes, S):
    """Assignment ``code`` (base 3, candidate ``a`` the ``a``-th digit: 0 stick, 1 slip +,
    2 slip -) into ``modes``; the sticking candidates, in order, into ``S``.  Returns
    their number."""
    c = code
    nS = nZ - nZ  # (0 as a variable: see _exact.slots.mode_rows)
    for a in range(nZ):
        dgt = c % 3
        c //= 3
        e = Z[a]
        if dgt == 0:
            modes[e] = 0
            S[nS] = e
            nS += 1
        elif dgt == 1:
            modes[e] = 1
        else:
            modes[e] = -1
    return nS


@njit(inline="always")
def stick_violation(phi, bound):
    """How far a sticking group's force ``phi`` is outside its bound (relative, > 0), else
    0: sticking needs ``|phi| < F`` strictly."""
    ex = abs(phi) - bound
    if ex >= 0.0:
        return ex / bound + 1e-300
    return 0.0


@njit(inline="always")
def slip_violation(me, wd, dee, bound):
    """How much a group slipping with sign ``me`` accelerates against it (``wd`` its
    relative acceleration, relative to what the bound itself produces, ``D_ee·F``), else
    0.  At a stick-slip boundary that acceleration is zero to round-off, so 1e-9 of
    ``D_ee·F`` is allowed (else both directions could fail by one ulp)."""
    if me * wd < -1e-9 * dee * bound:
        return -me * wd / (dee * bound) if dee > 0 else 1.0
    return 0.0
