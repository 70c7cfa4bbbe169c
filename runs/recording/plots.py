"""Figures written by the commands (matplotlib Figures saved to files, no pyplot)."""

from __future__ import annotations

import numpy as np

__all__ = [
    "figure",
    "plot_angular",
    "plot_potential_grid",
    "plot_potentials",
    "plot_spike_boxes",
    "plot_spike_grid",
]

NEURON_COLORS = ("tab:red", "tab:purple", "tab:blue", "tab:green")


def figure(nrows=1, ncols=1, figsize=None, **kwargs):
    """(figure, axes) like ``plt.subplots``, on a Figure of its own: no pyplot, so
    neither the process's backend nor a user's open figures are touched."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)


def plot_potentials(path, potentials, spikes, params, title="", fps=None) -> None:
    """The paper's Fig. 4: each neuron's potential with its spiking threshold and spikes."""
    from neural import NEURONS

    fps = fps or params.fps
    t = np.arange(len(potentials)) / fps
    thresholds = params.spike_thresholds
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


_POTENTIAL_LIMITS = ((0.45, 1.02), (0.45, 1.02), (-0.02, 1.02), (-1.02, 0.02))


def plot_potential_grid(path, courses, params, fps=None) -> None:
    """Fig. 4 laid out as in the paper: one column a course, one row a neuron.

    ``courses``: a list of (title, potentials (T, 4), spikes (T, 4)).
    """
    from neural import NEURONS

    fps = fps or params.fps
    fig, axes = figure(4, len(courses), figsize=(3.2 * len(courses), 7), sharey="row",
                       squeeze=False)
    for j, (title, potentials, spikes) in enumerate(courses):
        t = np.arange(len(potentials)) / fps
        for k in range(4):
            ax = axes[k, j]
            ax.plot(t, potentials[:, k], color=NEURON_COLORS[k], lw=1.0)
            ax.axhline(params.spike_thresholds[k], ls="--", color="k", lw=0.8)
            fired = spikes[:, k] > 0
            ax.plot(t[fired], np.full(fired.sum(), _POTENTIAL_LIMITS[k][1] - 0.04), "|",
                    color="k", ms=5)
            ax.set_ylim(*_POTENTIAL_LIMITS[k])
            if j == 0:
                ax.set_ylabel(NEURONS[k])
        axes[0, j].set_title(title, fontsize=9)
        axes[-1, j].set_xlabel("time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def _boxes(ax, counts, positions=None, width=0.6, colors=NEURON_COLORS) -> None:
    """Box plot of each column of ``counts`` (repeats, neurons), one colour a neuron."""
    counts = np.asarray(counts, dtype=float)
    positions = np.arange(counts.shape[1]) if positions is None else positions
    parts = ax.boxplot(counts, positions=positions, widths=width, patch_artist=True,
                       showfliers=True, flierprops=dict(markersize=3))
    for box, color in zip(parts["boxes"], colors):
        box.set_facecolor(color)
        box.set_alpha(0.6)
    for line in parts["medians"]:
        line.set_color("k")


def plot_spike_boxes(path, counts, title="") -> None:
    """Fig. 5, one panel: spikes a course of each neuron over the repeats."""
    from neural import NEURONS

    fig, ax = figure(figsize=(5, 3.6))
    _boxes(ax, counts)
    ax.set_xticks(range(4), NEURONS)
    ax.set_ylabel("spikes a course")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def plot_spike_grid(path, counts, patterns, speeds, title="") -> None:
    """Fig. 5: rows speeds, columns patterns; ``counts[(pattern, speed)]`` is (repeats, 4)."""
    from neural import NEURONS

    fig, axes = figure(len(speeds), len(patterns), figsize=(3.0 * len(patterns),
                                                            2.3 * len(speeds)),
                       squeeze=False, sharex=True)
    for i, speed in enumerate(speeds):
        for j, pattern in enumerate(patterns):
            ax = axes[i, j]
            _boxes(ax, counts[(pattern, float(speed))])
            ax.set_xticks(range(4), NEURONS, fontsize=7)
            top = max(5.0, 1.08 * float(np.max(counts[(pattern, float(speed))])))
            ax.set_ylim(-0.04 * top, top)  # an all-zero panel still reads as zero
            if i == 0:
                ax.set_title(pattern)
            if j == 0:
                ax.set_ylabel(f"{speed:g} cm/s\nspikes a course")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def plot_angular(path, angles, counts, title="") -> None:
    """Fig. 6: spikes a course against the approach angle; ``counts`` is (angles, repeats, 4).

    Top: LGMD1 and LGMD2, bottom: DSN-R and DSN-L, boxes side by side at each angle.
    """
    from neural import NEURONS

    angles = np.asarray(angles, dtype=float)
    step = np.min(np.diff(angles)) if len(angles) > 1 else 15.0
    width = 0.3 * step
    fig, axes = figure(2, 1, figsize=(7, 5.5), sharex=True)
    for ax, pair in zip(axes, ((0, 1), (2, 3))):
        for side, k in zip((-0.5, 0.5), pair):
            _boxes(ax, counts[:, :, k].T, positions=angles + side * 1.05 * width,
                   width=width, colors=[NEURON_COLORS[k]] * len(angles))
            ax.plot([], [], "s", color=NEURON_COLORS[k], alpha=0.6, label=NEURONS[k])
        ax.set_ylabel("spikes a course")
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xticks(angles, [f"{a:+g}" for a in angles])
    axes[-1].set_xlabel("approach angle (deg, + = from the observer's left)")
    axes[0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
