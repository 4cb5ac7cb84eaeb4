"""The packed form of a compiled network: what every kernel reads, and what they write.

The constant data of a network are two flat arrays (built by :func:`pack`):

* ``P`` (float64): the ``N_MATS`` matrices ``I_*`` flattened row-major, one after another,
  then the source parameters (``npr x N_SRC_PAR``), the applied-force source parameters
  (``nfs x N_SRC_PAR``), the hysteretic elements' parameters (``nh x N_HPAR``, see
  :mod:`inerter.engine._hysteresis`) and last the sources' shared table (so that runs of
  a batch with tables of different lengths can be zero-padded at the end).
* ``IX`` (int64): a header of ``N_HEAD`` entries (sizes ``H_NF .. H_NFS`` and ``H_NH``,
  offsets into ``P`` ``H_OSPAR .. H_OTAB``, ``H_OHPAR`` and ``H_OMAT + I_*``, offsets into
  ``IX`` of the source kinds, force-source kinds, kinematic flags and hysteretic elements
  ``H_XSK .. H_XKIN``, ``H_XHK``, and per matrix a flag ``H_NZ + I_*`` that is 0 where the
  matrix is structurally zero, so that its terms are skipped: they would only add exact
  zeros), followed by those integer vectors (a hysteretic element is its kind and the
  coordinates of its two nodes, free ``0 .. nf-1``, driven ``nf ..``, ground ``-1``).

The kernels' state of a run is ``[x (nf), v (nf), s (N_HSTATE per hysteretic element),
energies (N_ENERGY)]`` (:func:`state_size`); the exact method takes no hysteretic
elements, so its energies follow ``v``.

The matrices, for free coordinates ``x`` (``nf``), prescribed ones ``xp`` (``npr``),
friction groups (``nfr``), controlled forces ``u`` (``nu``) and applied-force sources
(``nfs``)::

    M x'' + C x' + K x = Fs fs(t) - Mfp ap - Cfp vp - Kfp xp - Gf phi - Uf u

``I_MINV`` is ``M_ff^-1``; ``G``, ``U`` the incidence of the friction and force elements
(``f`` rows: free coordinates, ``p`` rows: prescribed ones); ``I_MINVG = M^-1 Gf`` and
``I_DEL = Gf' M^-1 Gf`` (the Delassus matrix of the friction groups); the ``p*`` blocks
give the reactions at the prescribed coordinates.

Both methods record the same :class:`Trace` of a run: the free coordinates' ``x``,
``v``, ``a``, the friction groups' forces ``phi`` and modes ``mode``, the ``N_ENERGY``
cumulative energies (damping, friction, actuators, input work, hysteretic elements) and
the hysteretic elements' forces ``hforce``.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from ._hysteresis import N_HSTATE
from ._jit import njit

__all__ = ["Trace", "empty_trace", "pack", "state_size", "unpack"]

# ---------------------------------------------------------------------------
# status codes of a run (failures are data in a batch; see ``results.Status``)
STATUS_OK = 0
STATUS_ZENO = 1  # too many events inside one step
STATUS_LCP = 2  # no consistent stick/slip assignment found (degenerate network)
STATUS_NONFINITE = 3  # the state became NaN or infinite

N_ENERGY = 5  # damping, friction, actuators, input work, hysteretic elements
MAX_EVENTS_PER_STEP = 64

# indices into the matrix tuple (``CompiledSystem.mats``) and of the packed matrices
I_MINV, I_CFF, I_KFF, I_MFP, I_CFP, I_KFP, I_GF, I_GP, I_UF, I_UP = range(10)
I_MPF, I_MPP, I_CPF, I_CPP, I_KPF, I_KPP, I_MINVG, I_DEL, I_FSF = range(10, 19)
N_MATS = 19

# header of the packed index array ``IX``
H_NF = 0  # free coordinates
H_NP = 1  # prescribed coordinates (displacement sources)
H_NFR = 2  # friction elements (groups)
H_NU = 3  # controlled-force elements
H_NFS = 4  # applied-force sources
H_OSPAR = 5  # P offset of the source parameters
H_OFSPAR = 6  # P offset of the applied-force source parameters
H_OTAB = 7  # P offset of the table
H_XSK = 8  # IX offset of the source kinds
H_XFK = 9  # IX offset of the applied-force source kinds
H_XKIN = 10  # IX offset of the kinematic flags of the friction elements
H_OMAT = 11  # P offsets of the matrices: IX[H_OMAT + I_*]
H_NZ = H_OMAT + N_MATS  # structurally nonzero flags: IX[H_NZ + I_*]
H_NH = H_NZ + N_MATS  # hysteretic elements
H_OHPAR = H_NH + 1  # P offset of their parameters (nh x N_HPAR)
H_XHK = H_NH + 2  # IX offset of their (kind, coordinate i, coordinate j), nh x 3
N_HEAD = H_NH + 3

#: What a run records, each with a leading time dimension: x, v, a of the free
#: coordinates, the friction groups' forces and modes, the cumulative energies, the
#: hysteretic elements' forces.  A one-row Trace is the state at a segment's end (what a
#: controller measures).
Trace = namedtuple("Trace", ["x", "v", "a", "phi", "mode", "energy", "hforce"])


@njit(inline="always")
def trace_row(tr, r):
    """Run ``r``'s :class:`Trace` out of a batch's (each array's row ``r``)."""
    return Trace(tr.x[r], tr.v[r], tr.a[r], tr.phi[r], tr.mode[r], tr.energy[r], tr.hforce[r])


def empty_trace(n_rows: int, nf: int, ng: int, lead: tuple = (), nh: int = 0) -> Trace:
    """A zeroed :class:`Trace` of ``n_rows`` rows (with leading dimensions ``lead``)."""
    return Trace(np.zeros(lead + (n_rows, nf)), np.zeros(lead + (n_rows, nf)),
                 np.zeros(lead + (n_rows, nf)), np.zeros(lead + (n_rows, ng)),
                 np.zeros(lead + (n_rows, ng), dtype=np.int64),
                 np.zeros(lead + (n_rows, N_ENERGY)), np.zeros(lead + (n_rows, nh)))


def state_size(nf: int, nh: int = 0) -> int:
    """Length of a run's kernel state: ``[x, v, hysteretic states, energies]``."""
    return 2 * nf + N_HSTATE * nh + N_ENERGY


def pack(mats, src_kind, src_par, fsrc_kind, fsrc_par, table, kinematic, hkind=(), hpar=()):
    """The flat ``(P, IX)`` form of a compiled system (plain Python, see the module
    docstring for the layout)."""
    mats = [np.asarray(m, dtype=np.float64) for m in mats]
    src_kind = np.asarray(src_kind, dtype=np.int64).ravel()
    fsrc_kind = np.asarray(fsrc_kind, dtype=np.int64).ravel()
    kinematic = np.asarray(kinematic, dtype=np.int64).ravel()
    src_par = np.asarray(src_par, dtype=np.float64).ravel()
    fsrc_par = np.asarray(fsrc_par, dtype=np.float64).ravel()
    table = np.asarray(table, dtype=np.float64).ravel()
    hkind = np.asarray(hkind, dtype=np.int64).ravel()
    hpar = np.asarray(hpar, dtype=np.float64).ravel()
    nf = mats[I_MINV].shape[0]
    npr, nfs, nfr = src_kind.size, fsrc_kind.size, kinematic.size
    sizes = [m.size for m in mats]
    offs = np.cumsum([0] + sizes)
    nmat = int(offs[-1])
    P = np.empty(nmat + src_par.size + fsrc_par.size + hpar.size + table.size)
    for k, m in enumerate(mats):
        P[offs[k]:offs[k + 1]] = m.ravel()
    o = nmat
    P[o:o + src_par.size] = src_par
    o += src_par.size
    P[o:o + fsrc_par.size] = fsrc_par
    o += fsrc_par.size
    P[o:o + hpar.size] = hpar
    o += hpar.size
    P[o:] = table
    IX = np.empty(N_HEAD + npr + nfs + nfr + hkind.size, dtype=np.int64)
    IX[H_NF], IX[H_NP], IX[H_NFR] = nf, npr, nfr
    IX[H_NU], IX[H_NFS] = mats[I_UF].shape[1], nfs
    IX[H_OSPAR] = nmat
    IX[H_OFSPAR] = nmat + src_par.size
    IX[H_OHPAR] = nmat + src_par.size + fsrc_par.size
    IX[H_OTAB] = nmat + src_par.size + fsrc_par.size + hpar.size
    IX[H_NH] = hkind.size // 3
    IX[H_XHK] = N_HEAD + npr + nfs + nfr
    IX[H_XSK] = N_HEAD
    IX[H_XFK] = N_HEAD + npr
    IX[H_XKIN] = N_HEAD + npr + nfs
    IX[H_OMAT:H_OMAT + N_MATS] = offs[:-1]
    IX[H_NZ:H_NZ + N_MATS] = [1 if m.any() else 0 for m in mats]
    IX[N_HEAD:N_HEAD + npr] = src_kind
    IX[N_HEAD + npr:N_HEAD + npr + nfs] = fsrc_kind
    IX[N_HEAD + npr + nfs:N_HEAD + npr + nfs + nfr] = kinematic
    IX[N_HEAD + npr + nfs + nfr:] = hkind
    return P, IX


@njit(linked=True)
def unpack(P, IX, MT):
    """The matrices of the packed system into ``MT[I_*]`` (zero-padded squares)."""
    nf = IX[H_NF]
    npr = IX[H_NP]
    nfr = IX[H_NFR]
    nu = IX[H_NU]
    nfs = IX[H_NFS]
    dims = (nf, nf, nf, nf, nf, nf, nf, npr, nf, npr, npr, npr, npr, npr, npr, npr, nf, nfr,
            nf)
    cols = (nf, nf, nf, npr, npr, npr, nfr, nfr, nu, nu, nf, npr, nf, npr, nf, npr, nfr, nfr,
            nfs)
    for k in range(N_MATS):
        o = IX[H_OMAT + k]
        nc = cols[k]
        for a in range(dims[k]):
            for b in range(nc):
                MT[k, a, b] = P[o + a * nc + b]
