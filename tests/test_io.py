"""Files out: the fast numeric CSV writer writes pandas' very text."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import inerter.io as io


def _frame(rng, n):
    cols = {}
    for j in range(int(rng.integers(1, 6))):
        kind = int(rng.integers(0, 4))
        if kind == 0:  # floats over many decades, with NaN, ±inf, -0 and whole numbers
            v = rng.normal(0.0, 10.0 ** rng.uniform(-12, 12), n)
            m = rng.uniform(size=n)
            v[m < 0.1] = np.nan
            v[(m >= 0.1) & (m < 0.15)] = np.inf
            v[(m >= 0.15) & (m < 0.2)] = -np.inf
            v[(m >= 0.2) & (m < 0.25)] = -0.0
            v[(m >= 0.25) & (m < 0.3)] = np.round(v[(m >= 0.25) & (m < 0.3)])
        elif kind == 1:
            v = rng.integers(-10**12, 10**12, n)
        elif kind == 2:
            v = rng.integers(0, 100, n).astype(np.uint32)
        else:
            v = rng.normal(size=n).astype(np.float32)
        cols[f"c{j}_N" if j else "a, quoted name"] = v
    return pd.DataFrame(cols)


@pytest.mark.parametrize("float_format", ["%.9g", "%.10g", "%.3e"])
def test_numeric_csv_is_pandas_text(tmp_path, monkeypatch, float_format):
    """Random numeric frames (several row chunks each): byte for byte what pandas
    writes, NaN as an empty field (quoted when it is the only column)."""
    monkeypatch.setattr(io, "_CSV_ROWS", 7)
    rng = np.random.default_rng(1)
    for i in range(60):
        df = _frame(rng, int(rng.integers(0, 40)))
        io.write_csv(df, tmp_path / "a.csv", float_format=float_format)
        df.to_csv(tmp_path / "b.csv", index=False, float_format=float_format)
        assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes(), i


def test_other_columns_go_through_pandas(tmp_path):
    df = pd.DataFrame({"ok": [True, False], "name": ["a", "b"], "x_m": [0.5, np.nan]})
    io.write_csv(df, tmp_path / "a.csv")
    assert (tmp_path / "a.csv").read_text() == df.to_csv(index=False, float_format="%.9g")


def test_save_figure_draws_once_and_writes_the_bytes_savefig_writes(tmp_path, monkeypatch):
    """``tight_layout`` leaves a do-nothing layout engine on a figure, which makes
    ``savefig`` draw it twice; ``save_figure`` takes it off for the save (one draw, the
    same PNG bytes) and puts it back."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.backends import backend_agg

    from inerter.io import save_figure

    def figure():
        fig, ax = plt.subplots(1, 2)
        ax[0].plot(np.sin(np.linspace(0, 9, 500)))
        ax[1].set_xlabel("time_s")
        fig.tight_layout()
        return fig

    draws = []
    draw = backend_agg.FigureCanvasAgg.draw
    monkeypatch.setattr(backend_agg.FigureCanvasAgg, "draw",
                        lambda self: draws.append(1) or draw(self))
    plain = figure()
    plain.savefig(tmp_path / "plain.png", format="png")
    n_plain = len(draws)  # (2 with the engine left on, matplotlib >= 3.6)
    fig = figure()
    engine = fig.get_layout_engine()
    save_figure(fig, tmp_path / "ours.png")
    assert len(draws) - n_plain == 1
    assert fig.get_layout_engine() is engine
    assert (tmp_path / "ours.png").read_bytes() == (tmp_path / "plain.png").read_bytes()
    plt.close("all")
