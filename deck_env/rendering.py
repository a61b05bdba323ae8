"""Rendering of DeckLanding: an RGB frame (matplotlib, Agg backend) and a one-line status."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from deck_env.env import DeckLandingEnv

_HISTORY_S = 20.0
_FIG_PX = (640, 400)


def _state(env: DeckLandingEnv) -> dict:
    obs = env._last_obs
    return env.layout.decode(obs)


def ansi_status(env: DeckLandingEnv) -> str:
    """One line: time, approach, time-to-go, deck now, predicted touchdown, last outcome."""
    v = _state(env)
    d = env._d
    t = float(d.grid.time(env._k_s + env._j))
    return (
        f"t={t:7.1f}s approach {env._approach}/{env.config.approach_budget} "
        f"ttg={v['time_to_go']:+5.1f}s | deck z={v['deck_z']:+5.2f}m vz={v['deck_vz']:+5.2f}m/s "
        f"roll={v['deck_roll']:+5.1f} pitch={v['deck_pitch']:+5.1f} | pred sink="
        f"{v['pred_sink_rate']:4.1f}m/s x={v['pred_touchdown_x']:+6.1f}m clr="
        f"{v['pred_ramp_clearance']:+5.2f}m | last: {env._last_outcome or '-'}"
    )


def _figure(env: DeckLandingEnv):
    if env._fig is None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(_FIG_PX[0] / 100, _FIG_PX[1] / 100), dpi=100)
        FigureCanvasAgg(fig)
        env._fig = fig
    return env._fig


def rgb_frame(env: DeckLandingEnv) -> np.ndarray:
    """``(H, W, 3)`` uint8 frame: deck height at the target (past), its forecast (ahead), the
    glideslope (hook height above the mean deck) and the aircraft now."""
    fig = _figure(env)
    fig.clear()
    ax = fig.add_subplot(1, 1, 1)
    d = env._d
    v = _state(env)
    t_now = float(d.grid.time(env._k_s + env._j))
    fs = d.record.fs
    i_now = int(np.floor((t_now - d.grid.t0) * fs + 1e-6))
    i0 = max(0, i_now - int(_HISTORY_S * fs))
    tt = d.record.time[i0 : i_now + 1] - t_now
    ax.plot(tt, d.deck[0, i0 : i_now + 1], color="tab:blue", label="deck z at target (past)")
    leads = env.layout.lead_times_s
    ax.plot(
        np.concatenate([[0.0], leads]), np.concatenate([[v["deck_z"]], v["fc_z_lead"]]), "o--",
        color="tab:orange", ms=4, label=f"forecast ({env.predictor_name})",
    )
    ttg = float(v["time_to_go"])
    speed_sink = env.approach.sink_rate
    tg = np.linspace(-_HISTORY_S, max(ttg, 0.0) + 2.0, 50)
    ax.plot(tg, speed_sink * (ttg - tg), color="tab:green", lw=1, label="glideslope (hook height)")
    h_now = speed_sink * ttg
    ax.plot([0.0], [min(h_now, 7.5)], marker=">", ms=10, color="k", label="aircraft")
    if h_now > 7.5:
        ax.annotate(f"hook {h_now:.0f} m up", (0.0, 7.5), xytext=(4, -12),
                    textcoords="offset points", fontsize=8)
    ax.axvline(ttg, color="gray", ls=":", lw=1)
    ax.set_ylim(-4.0, 8.0)
    ax.set_xlim(-_HISTORY_S, max(ttg, 0.0) + 3.0)
    ax.set_xlabel("time from now [s]")
    ax.set_ylabel("height above mean deck [m]")
    ax.set_title(
        f"approach {env._approach}  ttg {ttg:+.1f} s  pred sink {v['pred_sink_rate']:.1f} m/s  "
        f"x {v['pred_touchdown_x']:+.1f} m  last: {env._last_outcome or '-'}",
        fontsize=9,
    )
    ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    canvas = fig.canvas
    canvas.draw()
    buf = np.asarray(canvas.buffer_rgba())
    return np.ascontiguousarray(buf[..., :3])


def close(env: DeckLandingEnv) -> None:
    if env._fig is not None:
        env._fig.clear()
        env._fig = None
