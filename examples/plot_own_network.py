"""
A network of your own: an inerter absorber with friction
========================================================

Any mechanical network can be built from nodes and two-terminal elements with
:class:`inerter.Network` and run with :func:`inerter.simulate`, stick-slip included.
This example builds a 200-kg mass on a spring and a damper over a driven base, with a
50-kg absorber mass joined to it by a spring, an inerter and a Coulomb friction
element (the SAI's MR element), drives the base at the main mass's resonance, and
compares two friction bounds with the same network without the friction element.  The
energy balance from ``r.energy`` shows where the work of the drive goes.
"""

# %%
# Build the network
# -----------------
# Node ``"base"`` has no mass and is driven by a displacement
# :class:`~inerter.Sine` (10 mm at 1.6 Hz, near √(k1/m1)/2π = 1.59 Hz).  Every
# element's tension acts between its two nodes ``i`` and ``j``; units are SI
# (kg, N/m, N·s/m, kg of inertance, N of friction bound).
import matplotlib.pyplot as plt
import numpy as np

from inerter import Network, Sine, simulate


def build(friction_bound):
    net = Network()
    net.add_node("base")
    net.add_node("m1", mass=200.0)
    net.add_node("m2", mass=50.0)
    net.add_spring("k1", "m1", "base", 2.0e4)
    net.add_damper("c1", "m1", "base", 200.0)
    net.add_spring("k2", "m2", "m1", 5.0e3)
    net.add_inerter("b", "m2", "m1", 20.0)
    if friction_bound > 0:
        net.add_friction("f", "m2", "m1", friction_bound)
    net.prescribe("base", Sine(amplitude=0.01, frequency=1.6))
    return net


# %%
# Simulate with and without friction
# ----------------------------------
# With only sines as sources, ``simulate`` propagates each stick or slip mode with its
# matrix exponential (``solver="exact"``) and locates every mode switch.  Three
# friction bounds: none, 60 N (slips all the time once steady) and 150 N (sticks for
# part of each cycle).  Peaks are taken after the first 5 s.
runs = {bound: simulate(build(bound), duration=10.0, dt=1e-3) for bound in (0.0, 60.0, 150.0)}
t = runs[0.0].time
late = t >= 5.0
for bound, r in runs.items():
    print(f"bound {bound:5.0f} N: {r.n_events:3d} stick/slip events, steady peak "
          f"|x_m1| = {np.max(np.abs(r.node('m1')[0][late])) * 1e3:.1f} mm")

# %%
# Displacement and forces
# -----------------------
# The main mass's displacement for each bound, and for the 150-N run the forces
# (``r.forces[name]``, tension in N) of the inerter and the friction element; the
# shaded spans are where the friction element sticks (``r.mode("f") == 0``).
r = runs[150.0]
fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
for bound, run in runs.items():
    label = "without friction" if bound == 0 else f"friction bound {bound:g} N"
    ax1.plot(t, run.node("m1")[0] * 1e3, lw=1.0, label=label)
ax1.set_ylabel("displacement of m1 [mm]")
ax1.legend(fontsize=8, loc="upper center", ncol=3)
ax2.plot(t, r.forces["b"], label="inerter b")
ax2.plot(t, r.forces["f"], label="friction f (150 N)")
ax2.fill_between(t, 0, 1, where=r.mode("f") == 0, color="0.85", label="f sticking",
                 transform=ax2.get_xaxis_transform())
ax2.set_ylabel("tension [N]")
ax2.set_xlabel("time [s]")
ax2.legend(fontsize=8, loc="upper center", ncol=3)
for ax in (ax1, ax2):
    ax.margins(y=0.25)
    ax.grid(alpha=0.3)
fig.tight_layout()

# %%
# Energy balance
# --------------
# ``r.energy`` holds cumulative energies [J] of the 150-N run: the work of the drive
# ``input_J``, the change of stored energy ``stored_J`` (kinetic, inertance, spring)
# and what the dampers and the friction element dissipated.  ``balance_J`` (input −
# stored − dissipated) is zero up to round-off.
e = r.energy
fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True,
                               gridspec_kw={"height_ratios": [3, 1]})
for key in ("input_J", "stored_J", "damping_J", "friction_J"):
    ax1.plot(t, e[key], label=key)
ax1.set_ylabel("energy [J]")
ax1.legend(fontsize=8)
ax2.plot(t, e["balance_J"], color="k")
ax2.set_ylabel("balance [J]")
ax2.set_xlabel("time [s]")
for ax in (ax1, ax2):
    ax.grid(alpha=0.3)
fig.tight_layout()
print(f"largest |balance| {np.max(np.abs(e['balance_J'])):.1e} J of "
      f"{e['input_J'][-1]:.1f} J input")

plt.show()
