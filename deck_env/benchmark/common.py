"""Shared pieces of the env benchmark: making envs and the record sets."""

from __future__ import annotations

from typing import Any


def make_env(**kw: Any) -> Any:
    """``gymnasium.make("DeckLanding-v0", **kw)``; ``records={"test": [...], "train": []}`` is
    turned into a plain list of the test records (no train split: shrunk predictors learn
    their weights online)."""
    import gymnasium as gym

    import deck_env  # noqa: F401

    recs = kw.get("records")
    if isinstance(recs, dict) and not recs.get("train"):
        kw["records"] = list(recs["test"])
        if kw.get("split") == "test":
            kw.pop("split")
    return gym.make("DeckLanding-v0", **kw)


def record_sets(conditions: tuple[str, ...], quick: bool, hull: str = "ddg51"
                ) -> dict[str, dict[str, list[Any]]]:
    """``{condition: {"train": [...], "test": [...]}}`` of the synthesised set (quick: one
    10-minute test record and one 20-minute train record)."""
    from deck_env.motion import scone_like_set
    from deck_env.records import SPLITS

    out = {}
    for c in conditions:
        test = scone_like_set(conditions=(c,), realizations=SPLITS["test"], hull=hull)
        train = scone_like_set(conditions=(c,), realizations=SPLITS["train"], hull=hull)
        if quick:
            test = [r.window(r.time[0], r.time[0] + 600.0) for r in test[:1]]
            train = [r.window(r.time[0], r.time[0] + 1200.0) for r in train[:1]]
        out[c] = {"train": train, "test": test}
    return out
