"""The exact method: piecewise-linear propagation with events on the exact flow.

:mod:`.layout` (the augmented state and the workspace), :mod:`.slots` (per mode: rows,
propagators, quadratic forms), :mod:`.taylor` (the flow inside a step: Taylor
polynomial, roots, peaks), :mod:`.run` (events, single runs, batches of runs) and
:mod:`.lanes` (the vectorised batch kernel of sweeps).
"""
