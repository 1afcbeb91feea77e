"""Figures like the chapter's: forces vs time (Fig. 14.7, 14.14, 14.16), motion vs
time (Fig. 14.8), force vs position / phase plane (Fig. 14.9), and the
brachistochrone path (Fig. 14.11).  matplotlib is imported here only."""

from __future__ import annotations

import os
import tempfile


def pyplot():
    """matplotlib's pyplot (the Agg backend unless one is chosen), or an ImportError naming the extra."""
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover
        raise ImportError("plots need matplotlib: pip install 'ftgym[plot]'") from exc
    return plt


def save_figure(fig, path) -> None:
    """Write atomically: a half-written PNG never replaces a good one."""
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=d, suffix=os.path.splitext(path)[1] or ".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
        from .io import publish

        publish(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _finish(fig, path, title):
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig


def _mark_switches(ax, res):
    for sw in res.switches:
        ax.axvline(sw.time, color="0.6", lw=0.8, ls=":")


def plot_result(res, path=None, title=None, labels=None):
    """Three panels: actuator forces with their bounds, coordinates, phase plane."""
    plt = pyplot()
    n = res.forces.shape[1]
    labels = labels or [f"actuator {k}" for k in range(n)]
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    ax = axes[0]
    for k in range(n):
        (line,) = ax.plot(res.t, res.forces[:, k], label=labels[k])
        for b in res.limits[k]:
            ax.axhline(b, color=line.get_color(), lw=0.6, ls="--")
    _mark_switches(ax, res)
    ax.set(xlabel="t [s]", ylabel="force / torque", title="optimal control")
    ax.legend(fontsize=8)
    ax = axes[1]
    for k in range(n):
        ax.plot(res.t, res.q[:, k], label=f"q{k}")
    _mark_switches(ax, res)
    ax.set(xlabel="t [s]", ylabel="coordinate", title="motion")
    ax.legend(fontsize=8)
    ax = axes[2]
    for k in range(n):
        ax.plot(res.q[:, k], res.qd[:, k], label=f"q{k}")
    ax.set(xlabel="q", ylabel="qd", title="phase plane")
    return _finish(fig, path, title or f"t_f = {res.t_f:.6g} s")


def plot_mass_family(results, path=None, title=None):
    """Fig. 14.7-14.9 for a family of mass results (e.g. several mu)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    for name, res in results.items():
        lab = f"{name}, t_f={res.t_f:.4f} s"
        axes[0].plot(res.t, res.forces[:, 0], label=lab)
        axes[1].plot(res.t, res.q[:, 0], label=lab)
        axes[2].plot(res.q[:, 0], res.forces[:, 0], label=lab)
    axes[0].set(xlabel="t [s]", ylabel="f [N]", title="Fig. 14.7: force vs time")
    axes[1].set(xlabel="t [s]", ylabel="x [m]", title="Fig. 14.8: motion vs time")
    axes[2].set(xlabel="x [m]", ylabel="f [N]", title="Fig. 14.9: force vs position")
    for a in axes:
        a.legend(fontsize=7)
    return _finish(fig, path, title)


def plot_brachistochrone(res, path=None, title=None, reference=None):
    """Fig. 14.11: the optimal path (and a reference curve, e.g. the cycloid)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    ax = axes[0]
    ax.plot(res.x, res.y, ".-", ms=2, label=f"floating time, t_f={res.t_f:.6g} s")
    if reference is not None:
        ax.plot(reference[1], reference[2], "k--", lw=0.8, label=f"cycloid, t_f={reference[0]:.6g} s")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="path", aspect="equal")
    ax.legend(fontsize=8)
    ax = axes[1]
    ax.plot(res.t, res.speed)
    ax.set(xlabel="t [s]", ylabel="speed [m/s]", title="speed")
    return _finish(fig, path, title)
