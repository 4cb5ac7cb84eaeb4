"""
The device's design chain: geometry, fluid and coil to b and F_MR
=================================================================

The paper gives no geometry, coil or fluid data for its prototype, so the package ships
one (:data:`inerter.PROTOTYPE`, an :class:`~inerter.SAIDevice`) whose derived figures
match the paper's: 600 kg of inertance at 0 A (eq. 1), 310 N of friction and about
4 kN of force at 1 A.  This example walks the chain current → field in the gap →
yield stress of the MR fluid → field torque (eq. 5b) → field force F_MR (eq. 4), beside
the off-state viscous part (eq. 5a), and plots F_MR against the coil current and the
fluid's yield stress against the field.
"""

# %%
# The design summary
# ------------------
# :meth:`~inerter.SAIDevice.summary_text` lists the geometry, the inertance
# b = J (2π/p)², the fluid, the coil, the forces and the model's assumptions;
# :meth:`~inerter.SAIDevice.summary` gives the same figures as a dict, units in the keys.
import matplotlib.pyplot as plt
import numpy as np

from inerter import PROTOTYPE as device

print(device.summary_text())

# %%
# The chain, link by link
# -----------------------
# Each link is an object of its own and can be replaced
# (``dataclasses.replace(PROTOTYPE, fluid=..., coil=...)``): the coil gives the field
# H = N·I/l_g [A/m], the fluid its yield stress τ_y(H) [Pa], eq. 5b the torque T_MR [N·m]
# and the screw the force (2π/p)·T_MR [N].  :meth:`~inerter.SAIDevice.current_for_force`
# inverts the chain: the current a controller must command for a wanted F_MR.
current = np.linspace(0.0, device.coil.max_current, 101)  # A
field = device.coil.field(current)  # A/m
tau_y = device.fluid.yield_stress(field)  # Pa
torque = device.field_torque(current)  # N·m
force = device.field_force(current)  # N
assert np.allclose(force, device.transmission_ratio * torque)
print(f"F_MR = 2 kN needs {device.current_for_force(2000.0):.3f} A; "
      f"F_MR(1 A) = {device.max_field_force:.0f} N")

# %%
# The torque split
# ----------------
# The controllable force is F_MR = (2π/p)(T_vis + T_MR) (eq. 4): a viscous part
# c_vis·v that grows with the relative velocity v [m/s], and the field part, which
# does not (pure shear).  At the paper's 1 Hz, 20 mm the viscous share is small.
s = device.summary(frequency=1.0, amplitude=0.02)
print(f"at v = {s['reference_velocity_m_per_s']:.4f} m/s, 1 A: T_vis = "
      f"{s['viscous_torque_Nm']:.3f} N·m, T_MR = {s['field_torque_Nm']:.3f} N·m "
      f"(viscous {s['viscous_torque_share']:.1%}); f + F_MR = {s['total_force_N']:.0f} N")

# %%
# F_MR against current, τ_y against field
# ---------------------------------------
# Left: the field force, with the friction and the viscous force at the peak velocity
# of 1 Hz, 20 mm added, against the paper's "about 4 kN".  Right: Carlson's
# fit of MRF-132DG and the part of it the coil reaches (0-1 A); the fluid saturates,
# so each further ampere buys less force.
v_peak = s["reference_velocity_m_per_s"]
fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4))
ax0.plot(current, force / 1e3, label="field force F_MR(I)")
ax0.plot(current, (device.friction + force) / 1e3, "--", label="f + F_MR")
ax0.plot(current, (device.friction + device.controllable_force(current, v_peak)) / 1e3,
         ":", label=f"f + F_MR + c_vis·v at v = {v_peak:.3f} m/s")
ax0.axhline(4.0, color="0.5", lw=0.8, ls=":", label="paper: about 4 kN")
ax0.set_xlabel("coil current I [A]")
ax0.set_ylabel("force [kN]")
ax0.legend(fontsize=8)
h = np.linspace(0.0, 6e5, 301)  # A/m
ax1.plot(h / 1e3, device.fluid.yield_stress(h) / 1e3, color="0.5", label=device.fluid.name)
ax1.plot(field / 1e3, tau_y / 1e3, "C3", lw=2.5,
         label=f"reached by the coil, 0-{current[-1]:g} A")
ax1.axhline(device.fluid.saturation_yield_stress / 1e3, color="0.5", lw=0.8, ls=":",
            label="saturation")
ax1.set_xlabel("field in the gap H [kA/m]")
ax1.set_ylabel("yield stress τ_y [kPa]")
ax1.legend(fontsize=8, loc="lower right")
for ax in (ax0, ax1):
    ax.grid(alpha=0.3)
fig.tight_layout()

plt.show()
