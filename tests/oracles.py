"""Closed-form oracles and the small networks they solve, shared by the test modules
(``conftest.py`` puts ``tests/`` on the path, so this imports under plain ``pytest``)."""
from __future__ import annotations

import math

import numpy as np

from inerter import Network, Sine


def base_excited_sdof(m=2.0, c=8.0, k=2.0e4, amp=0.01, f=3.0, b=0.0):
    """Mass on spring + damper (+ inerter b to the base) over a sine-driven base."""
    net = Network()
    net.add_node("base")
    net.add_node("m", mass=m)
    net.add_spring("k", "m", "base", k)
    net.add_damper("c", "m", "base", c)
    if b:
        net.add_inerter("b", "m", "base", b)
    net.prescribe("base", Sine(amplitude=amp, frequency=f))
    return net


def sdof_closed_form(t, m=2.0, c=8.0, k=2.0e4, amp=0.01, f=3.0, b=0.0):
    """Exact response from rest: (m+b) x'' + c x' + k x = b ab + c vb + k xb, xb = A sin wt."""
    w = 2 * math.pi * f
    M = m + b
    Fhat = amp * (c * w - 1j * k + b * w * w * 1j)  # b*ab = -b A w^2 sin = Re(i b A w^2 e^{iwt})
    Z = Fhat / (k - M * w * w + 1j * c * w)
    zp = np.real(Z * np.exp(1j * w * t))
    zp0 = np.real(Z)
    vp0 = np.real(1j * w * Z)
    wn = math.sqrt(k / M)
    zeta = c / (2 * math.sqrt(k * M))
    wd = wn * math.sqrt(1 - zeta**2)
    C1 = -zp0
    C2 = (-vp0 + zeta * wn * C1) / wd
    return zp + np.exp(-zeta * wn * t) * (C1 * np.cos(wd * t) + C2 * np.sin(wd * t))
