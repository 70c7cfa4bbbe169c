"""Figures written by the commands (matplotlib, Agg backend)."""

from __future__ import annotations

import numpy as np

__all__ = ["figure", "plot_potentials"]

NEURON_COLORS = ("tab:red", "tab:purple", "tab:blue", "tab:green")


def figure(*args, **kwargs):
    """A matplotlib figure without touching any GUI backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


def plot_potentials(path, potentials, spikes, params, title="", fps=None) -> None:
    """The paper's Fig. 4: each neuron's potential with its spiking threshold and spikes."""
    import matplotlib.pyplot as plt

    from neural import NEURONS

    fps = fps or params.fps
    t = np.arange(len(potentials)) / fps
    thresholds = (params.lgmd1.threshold, params.lgmd2.threshold,
                  params.dsn.threshold, -params.dsn.threshold)
    limits = ((0.45, 1.02), (0.45, 1.02), (-0.02, 1.02), (-1.02, 0.02))
    fig, axes = figure(4, 1, figsize=(8, 8), sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(t, potentials[:, k], color=NEURON_COLORS[k], lw=1.2)
        ax.axhline(thresholds[k], ls="--", color="k", lw=0.8)
        fired = spikes[:, k] > 0
        ax.plot(t[fired], np.full(fired.sum(), limits[k][1] - 0.04), "|", color="k", ms=6)
        ax.set_ylim(*limits[k])
        ax.set_ylabel(NEURONS[k])
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
