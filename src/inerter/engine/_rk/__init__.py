"""The Runge-Kutta method: :mod:`.step` (the worker), :mod:`.run` (segments, events, batches)."""
