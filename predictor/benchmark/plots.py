"""The report's PNG figures, one function per figure (matplotlib is imported lazily, here only).

Each ``plot_*`` function takes its section's measurements and the figure directory, writes one
PNG atomically (:func:`predictor._lib.atomic_io.atomic_path`) and returns its file name.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from predictor._lib.atomic_io import atomic_path
from predictor.benchmark.settings import BOUND, SKILL_CHANNELS, SKILL_LEADS, measured_parts

__all__ = [
    "plot_all",
    "plot_calibration",
    "plot_fig10",
    "plot_fig11",
    "plot_hakusan",
    "plot_longmem",
    "plot_skill",
    "plot_timing",
]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, fig_dir: Path, name: str) -> str:
    plt = _pyplot()
    try:
        with atomic_path(fig_dir / name) as tmp:
            fig.savefig(tmp, dpi=110, bbox_inches="tight")
    finally:
        plt.close(fig)
    return name


def plot_fig10(sw: Mapping[str, Any], fig_dir: Path) -> str:
    """Fit RMSE against the number of sines (paper Fig. 10)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for w in sw["windows_s"]:
        d = sw["fit_nd_fast"][w]
        ax.plot(list(d), list(d.values()), marker="o", label=f"fast, {w:g} s")
    if sw["paper_fit_nd_50"]:
        d = sw["paper_fit_nd_50"]
        ax.plot(list(d), list(d.values()), "k--s", label="paper (as written), 50 s")
    ax.set(xlabel="number of sines", ylabel="fit RMSE / max|window|",
           title="Fig. 10 in kind: heave, low condition")
    ax.legend(fontsize=8)
    return _save(fig, fig_dir, "fig10_fit_rmse_vs_sines.png")


def plot_fig11(f11: Mapping[str, Any], fig_dir: Path) -> str:
    """Prediction RMSE against the prediction interval (paper Fig. 11)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for (w, name), c in f11["curves"].items():
        ax.plot(f11["L"], c, "--" if "paper" in name else "-", label=f"{name}, {w:g} s")
    ax.set(xlabel="prediction interval [s]", ylabel="prediction RMSE / max|window|",
           title="Fig. 11 in kind: heave, 10 sines")
    ax.legend(fontsize=8)
    return _save(fig, fig_dir, "fig11_pred_rmse_vs_interval.png")


def _speedups(ax: Any, tm: Mapping[str, Any]) -> None:
    for mode, st in (("paper", "--s"), ("paper corrected", ":^")):
        d = tm.get(mode) or {}
        ns = [n for n in d if n in tm["fast"]]
        if ns:
            ax.semilogy(ns, [d[n]["startup_s"] / tm["fast"][n]["startup_s"] for n in ns], st,
                        label=f"start-up, {mode} / fast")
            ax.semilogy(ns, [d[n]["update_s"] / tm["fast"][n]["update_s"] for n in ns],
                        st.replace("s", "x").replace("^", "v"),
                        label=f"real-time, {mode} / fast")


def plot_timing(tm: Mapping[str, Any], fig_dir: Path) -> str:
    """Start-up and real-time compute time and the speed-up (paper Figs. 12-13)."""
    plt = _pyplot()
    fig, axs = plt.subplots(1, 3, figsize=(13, 3.8))
    for mode, st in (("fast", "-o"), ("paper", "--s"), ("paper corrected", ":^")):
        d = tm.get(mode) or {}
        if not d:
            continue
        ns = list(d)
        axs[0].semilogy(ns, [d[n]["startup_s"] * 1e3 for n in ns], st, label=mode)
        axs[1].semilogy(ns, [d[n]["update_s"] * 1e3 for n in ns], st, label=mode)
    _speedups(axs[2], tm)
    axs[0].set(xlabel="number of sines", ylabel="ms", title="Fig. 12: start-up, 50 s window")
    axs[1].set(xlabel="number of sines", ylabel="ms", title="Fig. 13: real-time step (0.5 s)")
    axs[2].set(xlabel="number of sines", ylabel="ratio", title="speed-up of the fast mode")
    axs[2].axhline(50, color="grey", lw=0.8)
    for a in axs:
        a.legend(fontsize=7)
    return _save(fig, fig_dir, "fig12_13_timing.png")


def plot_skill(sk: Mapping[str, Any], realtime_skill: Mapping[tuple[str, str], Any],
               fig_dir: Path) -> str:
    """Skill against lead, one panel per channel, with the real-time sine fast run dotted."""
    plt = _pyplot()
    fig, axs = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
    for ax, ch in zip(axs.flat, SKILL_CHANNELS, strict=True):
        for (c, name), s in sk["skill"].items():
            if c == ch:
                ax.plot(sk["leads"], s, marker=".", label=f"{name} ({sk['n_windows'][(c, name)]})")
        rt = realtime_skill.get((ch, "sine fast"))
        if rt is not None:
            ax.plot(sk["leads"], rt, "k:", label="sine fast, real-time updates")
        ax.axhline(0, color="grey", lw=0.8)
        ax.set(title=ch, ylabel="skill vs window mean", ylim=(-1.5, 1.05))
        ax.legend(fontsize=6)
    for ax in axs[-1]:
        ax.set_xlabel("lead [s]")
    return _save(fig, fig_dir, "skill_vs_lead.png")


def plot_hakusan(hk: Mapping[str, Any], fig_dir: Path) -> str:
    """Skill against lead on the measured roll and pitch."""
    plt = _pyplot()
    fig, axs = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for ax, ch in zip(axs, ("roll", "pitch"), strict=True):
        for (c, name), s in hk["skill"].items():
            if c == ch:
                ax.plot(SKILL_LEADS, s, marker=".", label=name)
        ax.axhline(0, color="grey", lw=0.8)
        ax.set(title=f"HAKUSAN {ch} (measured, {hk['fs']:g} Hz)", xlabel="lead [s]",
               ylim=(-1.5, 1.05))
        ax.legend(fontsize=7)
    axs[0].set_ylabel("skill vs window mean")
    return _save(fig, fig_dir, "hakusan_skill.png")


def _part_panels(section: Mapping[str, Any], panel_height: float) -> tuple[Any, list]:
    """A figure with one panel per (part, channel) of a section measured on the test split and
    HAKUSAN, three to a row (unused panels hidden): the figure and ``(ax, part, channel,
    title)`` for each panel."""
    panels = [(label, part, ch) for _, label, part in measured_parts(section)
              for ch in part["channels"]]
    nrow = max(1, -(-len(panels) // 3))
    fig, axs = _pyplot().subplots(nrow, 3, figsize=(15, panel_height * nrow), squeeze=False,
                                  layout="constrained")
    for ax in list(axs.flat)[len(panels):]:
        ax.set_visible(False)
    return fig, [(ax, part, ch, f"{ch}, {label}")
                 for ax, (label, part, ch) in zip(axs.flat, panels, strict=False)]


def plot_longmem(lm: Mapping[str, Any], fig_dir: Path) -> str:
    """Section 7: skill against lead with the bound, one panel per (part, channel)."""
    fig, panels = _part_panels(lm, 4.2)
    for ax, part, ch, title in panels:
        for n in lm["methods"]:
            s = part["skill"].get((ch, n))
            if s is None:
                continue
            style = {"color": "k", "ls": "--", "lw": 2} if n == BOUND else {"marker": "."}
            ax.plot(lm["leads"], s, label=n, **style)
        ax.axhline(0, color="grey", lw=0.8)
        ax.set(title=title, xlabel="lead [s]", ylabel="skill vs 50 s window mean",
               ylim=(-1.0, 1.05))
        ax.legend(fontsize=6)
    return _save(fig, fig_dir, "longmem_skill.png")


def plot_calibration(cs: Mapping[str, Any], fig_dir: Path) -> str:
    """Section 8: reliability diagrams (nominal against observed coverage, pooled over the leads,
    Wilson intervals on the effective origins), one panel per (part, channel)."""
    fig, panels = _part_panels(cs, 4.4)
    for ax, part, ch, title in panels:
        ax.plot([0, 1], [0, 1], color="grey", lw=0.8)
        for n in cs["methods"]:
            row = part["rows"].get((ch, n))
            if row is None:
                continue
            rel = row["reliability"]
            err = [rel["observed"] - rel["low"], rel["high"] - rel["observed"]]
            ax.errorbar(rel["nominal"], rel["observed"], yerr=err, marker=".", capsize=2,
                        ls=":" if "unscaled" in n else "-", label=n)
        ax.set(title=title, xlabel="nominal coverage",
               ylabel="observed coverage (leads 1-15 s)", xlim=(0, 1), ylim=(0, 1))
        ax.legend(fontsize=6)
    return _save(fig, fig_dir, "calibration_reliability.png")


def plot_all(res: Mapping[str, Any], fig_dir: str | Path) -> list[str]:
    """Every figure of the report into ``fig_dir``; returns the file names written."""
    fig_dir = Path(fig_dir)
    names = [
        plot_fig10(res["sweep"], fig_dir),
        plot_fig11(res["fig11"], fig_dir),
        plot_timing(res["sweep"]["timing"], fig_dir),
        plot_skill(res["skill"], res["realtime"]["skill"], fig_dir),
    ]
    if "skill" in res["hakusan"]:
        names.append(plot_hakusan(res["hakusan"], fig_dir))
    lm = res.get("longmem", {"skipped": "not measured"})
    if "skipped" not in lm and any("skipped" not in lm[k] for k in ("test", "hakusan")):
        names.append(plot_longmem(lm, fig_dir))
    cs = res.get("calibration", {"skipped": "not measured"})
    if "skipped" not in cs and any("skipped" not in cs[k] for k in ("test", "hakusan")):
        names.append(plot_calibration(cs, fig_dir))
    return names
