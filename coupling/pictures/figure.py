"""Matplotlib figures for the line pictures, drawn the cheap way (profiles, capture efficiency).

- A bare ``Figure`` on an Agg canvas: no ``pyplot`` (its import and its figure manager cost, and nothing
  here is shown on screen), created at the dpi it is saved at, so text is measured once.
- Fixed margins in inches instead of ``tight_layout``: the labels of these pictures are known in advance,
  and ``tight_layout`` draws every text once more to measure it.
- No mathtext: a scale of 10⁻³ goes into the axis label in Unicode superscripts ("[10⁻³ kg/(m² s)]"), where
  matplotlib's offset text would need its TeX parser (seconds on the first use in a process).

Matplotlib is imported by ``new_figure`` only, when a picture is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

DPI = 120
SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def new_figure(width: float, height: float, *, left: float, right: float, top: float, bottom: float,
               rows: int = 1, gap: float = 0.0):
    """(figure, axes list): ``rows`` axes stacked in a figure of ``width`` x ``height`` inches, with margins
    and the gap between axes in inches."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    axes_height = (height - top - bottom - gap * (rows - 1)) / rows
    fig.subplots_adjust(left=left / width, right=1.0 - right / width, top=1.0 - top / height,
                        bottom=bottom / height, hspace=gap / axes_height if rows > 1 else 0.0)
    axes = [fig.add_subplot(rows, 1, i + 1) for i in range(rows)]
    return fig, axes


def save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def decade_scale(values) -> int:
    """The power of ten (a multiple of 3) that brings the largest |value| into 1..1000; 0 when it is already
    between 0.01 and 1000 (or there is nothing)."""
    values = np.asarray(values, float)
    values = np.abs(values[np.isfinite(values)])
    top = float(values.max()) if len(values) else 0.0
    if top == 0.0 or 1e-2 <= top < 1e3:
        return 0
    return 3 * int(np.floor(np.floor(np.log10(top)) / 3))


def scaled_label(label: str, exponent: int) -> str:
    """'deposition flux [kg/(m² s)]' with 10⁻³ -> 'deposition flux [10⁻³ kg/(m² s)]' (values divided by 10⁻³);
    '[1/m²]' with 10⁶ -> '[10⁶/m²]'."""
    if exponent == 0:
        return label
    power = "10" + str(exponent).translate(SUPERSCRIPT)
    if label.endswith("]") and "[" in label:
        head, unit = label[:-1].rsplit("[", 1)
        return f"{head}[{power}{unit[1:]}]" if unit.startswith("1/") else f"{head}[{power} {unit}]"
    return f"{label} [{power}]"
