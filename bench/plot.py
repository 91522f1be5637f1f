"""Footstep plans drawn like the paper's figures: regions as labelled boxes, left footsteps as
blue circles and right ones as red stars, black orientation arrows, step numbers in brown, the
goal pose. Drawn from saved data only (a scenario and a plan), never by solving."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402


def draw_plan(scenario, footsteps, trace=None, path=None, title=None, ax=None, feet=None):
    """Draw a plan; save to ``path`` (PNG/PDF by suffix) when given. Returns the figure.
    ``feet`` (left/right per footstep) defaults to the fixed alternation."""
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(3.5, 3.5), dpi=200)
    else:
        fig = ax.figure
    for r in scenario.regions:
        ax.add_patch(Polygon(r.vertices, closed=True, facecolor="#cfeccf", edgecolor="#2e7d32", lw=0.8))
        xs, ys = zip(*r.vertices)
        ax.text(sum(xs) / len(xs), sum(ys) / len(ys), r.name, ha="center", va="center",
                fontsize=7, color="#2e7d32", alpha=0.8)
    arrow = 0.12
    for k, (x, y, th) in enumerate(footsteps or []):
        left = (feet[k] == "left") if feet else k % 2 == 0
        ax.plot(x, y, "o" if left else "*", color="tab:blue" if left else "tab:red",
                ms=4 if left else 6, zorder=3)
        ax.annotate("", xy=(x + arrow * math.cos(th), y + arrow * math.sin(th)), xytext=(x, y),
                    arrowprops=dict(arrowstyle="-|>", lw=0.6, color="black", mutation_scale=5), zorder=4)
        ax.text(x + 0.03, y + 0.03, str(k + 1), fontsize=5, color="saddlebrown", zorder=5)
    gx, gy, gt = scenario.goal
    ax.plot(gx, gy, "x", color="black", ms=6, mew=1.2, zorder=3)
    ax.annotate("", xy=(gx + 1.5 * arrow * math.cos(gt), gy + 1.5 * arrow * math.sin(gt)), xytext=(gx, gy),
                arrowprops=dict(arrowstyle="-|>", lw=0.8, color="dimgray", mutation_scale=6))
    ax.plot([], [], "o", color="tab:blue", ms=4, label="left foot")
    ax.plot([], [], "*", color="tab:red", ms=6, label="right foot")
    ax.plot([], [], "x", color="black", ms=6, label="goal")
    ax.legend(fontsize=6, loc="best", framealpha=0.8)
    ax.set_aspect("equal")
    ax.autoscale_view()
    xmin, xmax, ymin, ymax = scenario.bounds_box()
    ax.set_xlim(xmin - 0.2, xmax + 0.2)
    ax.set_ylim(ymin - 0.2, ymax + 0.2)
    ax.set_xlabel("x (m)", fontsize=7)
    ax.set_ylabel("y (m)", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.set_title(title or f"{scenario.name}: {scenario.mission_label or scenario.formula}", fontsize=7)
    if own:
        fig.tight_layout()
    if path is not None:
        fig.savefig(path)
        if own:
            plt.close(fig)
    return fig
