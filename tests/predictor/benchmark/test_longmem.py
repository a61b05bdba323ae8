"""Section 7 (``predictor.benchmark.longmem``): the online shrinkage rows computed from a base
run equal ``ShrunkPredictor(online=True)``'s forecasts, and the settings that mirror the env's."""

from __future__ import annotations

import numpy as np
import pytest

from predictor import ARPredictor, ShrunkPredictor, WindowMeanPredictor, decaying_prior
from predictor._lib.rolling_origin import rolling_origin
from predictor.benchmark.longmem import RUN_LEADS, method_names, online_shrunk_forecast
from predictor.benchmark.settings import (
    ONLINE_ENV_NAMES,
    ONLINE_PRIORS,
    ONLINE_SHRINK_LEADS,
    SKILL_LEADS,
)


def _series(n, fs, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    y = sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 6)) for f in rng.uniform(0.05, 0.2, 4))
    return y + 0.3 * rng.standard_normal(n) + 0.2


N0 = ONLINE_PRIORS["AR"][1]


def _online(base, prior=None, prior_origins=N0):
    prior = (1.0,) * len(ONLINE_SHRINK_LEADS) if prior is None else prior
    return ShrunkPredictor(base, ONLINE_SHRINK_LEADS, prior, online=True,
                           prior_origins=prior_origins)


@pytest.mark.parametrize(("make", "fs", "step", "prior", "n0"), [
    (lambda: ARPredictor(), 4.0, 2, None, N0),
    (lambda: ARPredictor(), 2.0, 3, None, N0),  # 1.5 s updates
    (lambda: WindowMeanPredictor(), 4.0, 2, None, N0),  # g = 0: the prior
    (lambda: ARPredictor(), 4.0, 2, [0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.0, 0.5, 1.0],
     5.0),
])
def test_online_rows_equal_the_online_shrunk_predictor(make, fs, step, prior, n0):
    y = _series(int(180 * fs), fs, seed=int(fs) + step)
    window_s = 40.0
    org = np.arange(int(window_s * fs) - 1, y.size - int(20 * fs) - 1, step)
    base = rolling_origin(make(), y, fs, window_s, RUN_LEADS, origins=org, mode="update")
    mine, w = online_shrunk_forecast(base.predictions, base.window_mean, y, fs, org, RUN_LEADS,
                                     SKILL_LEADS, prior=prior, prior_origins=n0)
    ref = rolling_origin(_online(make(), prior, n0), y, fs, window_s, SKILL_LEADS, origins=org,
                         mode="update")
    np.testing.assert_allclose(mine, ref.predictions, rtol=0, atol=1e-12)
    assert w.shape == (org.size, len(ONLINE_SHRINK_LEADS))
    first = np.ones(len(ONLINE_SHRINK_LEADS)) if prior is None else prior
    np.testing.assert_array_equal(w[0], first)  # nothing has matured at the fit
    if make().__class__ is ARPredictor:
        assert np.ptp(w[:, -1]) > 0.05  # the weights did learn (a test that can fail)


def test_online_weights_need_the_weight_points_in_the_run():
    y = _series(400, 4.0, 0)
    with pytest.raises(ValueError, match="lack the weight points"):
        online_shrunk_forecast(np.zeros((3, 20)), np.zeros(3), y, 4.0, np.arange(100, 103),
                               SKILL_LEADS, SKILL_LEADS)


def test_section7_rows_have_an_online_row_after_each_shrunk_row():
    names = method_names()
    for base in ("sine fast", "sine long", "AR"):
        i = names.index(f"shrunk {base}")
        assert names[i + 1] == f"shrunk {base}, online"


def test_online_settings_are_the_environments():
    shrink = pytest.importorskip("deck_env.forecasts.shrinkage")
    assert ONLINE_SHRINK_LEADS == shrink.SHRINK_LEADS_S
    assert set(ONLINE_ENV_NAMES) == set(ONLINE_PRIORS)
    for name, env_name in ONLINE_ENV_NAMES.items():
        assert ONLINE_PRIORS[name] == shrink.ONLINE_PRIORS[env_name]
        decay_s, n0 = ONLINE_PRIORS[name]
        p = shrink.Shrinkage(lambda c: []).online(ARPredictor(), env_name)
        assert p.lead_times_s == ONLINE_SHRINK_LEADS and p.online_memory_s is None
        assert p.weights == decaying_prior(ONLINE_SHRINK_LEADS, decay_s)
        assert p.prior_origins == n0


def test_the_never_worse_target_has_a_row_for_the_online_weights():
    from predictor.benchmark.verdicts import longmem_targets

    leads = np.asarray(SKILL_LEADS)
    rng = np.random.default_rng(2)

    def row(c):
        return np.full(leads.size, c), c + 0.01 * rng.standard_normal((300, leads.size))

    def lm(offline, online):
        skill, boot = {}, {}
        for n, c in (("shrunk AR", offline), ("shrunk AR, online", online), ("AR", -1.0)):
            skill[("heave", n)], boot[("heave", n)] = row(c)
        return {"leads": leads, "test": {"channels": ["heave"], "skill": skill, "boot": boot},
                "hakusan": {"skipped": "x"}}

    off, on = longmem_targets(lm(0.2, -0.1))
    assert off[0].startswith("no shrunk predictor worse than the 50 s window mean at any lead "
                             "(train-split weights; test split")
    assert off[2] == "met" and "0 of 20" in off[1]  # the AR's own -1 is not a shrunk row
    assert on[0].startswith("no shrunk predictor with online weights worse")
    assert on[2] == "NOT met" and "20 of 20" in on[1] and "shrunk AR, online" in on[1]
    off, on = longmem_targets(lm(-0.1, 0.2))
    assert (off[2], on[2]) == ("NOT met", "met")
    only_offline = lm(0.2, 0.2)
    for d in ("skill", "boot"):
        del only_offline["test"][d][("heave", "shrunk AR, online")]
    assert len(longmem_targets(only_offline)) == 1  # no online rows measured: no online target


def test_the_best_sine_target_compares_sine_long_with_the_ar_at_5_s():
    from predictor.benchmark.verdicts import sine_long_target

    leads = np.asarray(SKILL_LEADS)
    rng = np.random.default_rng(3)

    def lm(sine5, ar5):
        skill, boot = {}, {}
        for n, c in (("sine long", sine5), ("AR", ar5)):
            s = np.linspace(0.9, -0.2, leads.size)
            s[4] = c
            skill[("roll", n)] = s
            boot[("roll", n)] = s + 0.01 * rng.standard_normal((200, leads.size))
        return {"leads": leads, "test": {"channels": ["roll"], "skill": skill, "boot": boot}}

    (what, cells, status), = sine_long_target(lm(0.65, 0.79))
    assert what.startswith("best sine summation (`sine long`) within 0.1 of the AR's 5 s skill")
    assert cells.startswith("roll +0.65 vs +0.79 (difference -0.14 [")
    assert status.startswith("NOT met (short of AR - 0.1 at roll by 0.04")
    assert sine_long_target(lm(0.70, 0.79))[0][2] == "met"
    assert sine_long_target(lm(0.69, 0.80))[0][2].startswith("NOT met")
    no_sine = lm(0.7, 0.8)
    del no_sine["test"]["skill"][("roll", "sine long")]
    assert sine_long_target(no_sine) == []
    assert sine_long_target({"leads": leads, "test": {"skipped": "x"}}) == []
