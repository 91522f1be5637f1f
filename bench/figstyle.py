"""The figures' common style: one IEEE column wide, small fonts, a marker per encoding, and
saving as PNG and PDF (no creation date, so the same table draws the same files)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

WIDTH = 3.5  # inches: one IEEE column
#: markers of the encodings, in registry order
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "*")

plt.rcParams.update({"font.size": 7, "axes.labelsize": 7, "legend.fontsize": 6,
                     "xtick.labelsize": 6, "ytick.labelsize": 6, "axes.titlesize": 7})


def encoding_marker(encoding: str, order: list[str]) -> str:
    return MARKERS[order.index(encoding) % len(MARKERS)] if encoding in order else "."


def table_encodings(df) -> list[str]:
    """The encodings in the order of the table (the harness runs them in registry order)."""
    return list(dict.fromkeys(df["encoding"].astype(str)))


def save_figure(fig, out: Path, name: str, layout: bool = True) -> list[Path]:
    """``fig`` as ``out/name.png`` and ``.pdf`` (``layout``: tight, else as the caller laid it out)."""
    paths = []
    if layout:
        fig.tight_layout()
    for ext in ("png", "pdf"):
        p = out / f"{name}.{ext}"
        # no creation date in the PDF: the same table draws the same files
        fig.savefig(p, dpi=200, metadata={"CreationDate": None} if ext == "pdf" else None)
        paths.append(p)
    plt.close(fig)
    return paths


def clock_label(df) -> str:
    """How the table's times count, for the axes: "CPU", "wall" or "CPU or wall" (its rows'
    ``clock``, which :func:`table.read` gives every row of an older table too)."""
    clocks = set(df["clock"]) or {"cpu"}
    return {"cpu": "CPU", "wall": "wall"}[clocks.pop()] if len(clocks) == 1 else "CPU or wall"
