"""The BLAS record (``blas_info``) and the sine engine under two OpenBLAS kernels (issue 22,
item 8: reproducible across machines)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from predictor._lib.blas import CORETYPE_VARIABLE, blas_info, single_threaded_blas

ROOT = Path(__file__).resolve().parents[3]
POOL_KEYS = {"vendor", "version", "core_type", "threads", "filepath"}
KERNELS = ("Haswell", "Nehalem")


def _str_or_none(v) -> bool:
    return v is None or isinstance(v, str)


def test_blas_info_keys_and_types() -> None:
    info = blas_info()
    assert set(info) == POOL_KEYS | {"coretype_override", "pools"}
    assert json.loads(json.dumps(info)) == info
    for key in ("vendor", "version", "core_type", "filepath", "coretype_override"):
        assert _str_or_none(info[key]), key
    assert isinstance(info["pools"], list) and info["pools"], "numpy's BLAS was not found"
    for pool in info["pools"]:
        assert set(pool) == POOL_KEYS
        assert isinstance(pool["threads"], int) and pool["threads"] >= 1
        assert pool["filepath"] is None or os.sep not in pool["filepath"]  # basename only
    # the top-level fields are numpy's library, listed first
    assert {k: info[k] for k in POOL_KEYS} == info["pools"][0]


def test_blas_info_follows_thread_limit_and_override(monkeypatch) -> None:
    with single_threaded_blas():
        assert blas_info()["threads"] == 1
        assert all(p["threads"] == 1 for p in blas_info()["pools"])
    monkeypatch.setenv(CORETYPE_VARIABLE, "Nehalem")
    assert blas_info()["coretype_override"] == "Nehalem"
    monkeypatch.delenv(CORETYPE_VARIABLE)
    assert blas_info()["coretype_override"] is None


# -- the sine engine under two kernels ---------------------------------------------------------
# A deck-motion-like series: three swell sines, a slow drift and noise, 60 s at 10 Hz. Cold:
# independent start-up fits of 30 s windows; warm: one fit, then the env tracker's pattern of
# ``update`` calls with 1 s of new samples each.
_CHILD = textwrap.dedent("""
    import json
    import numpy as np
    from predictor import SineSummationPredictor
    from predictor._lib.blas import blas_info, single_threaded_blas

    fs, window, step = 10.0, 300, 10
    t = np.arange(600) / fs
    rng = np.random.default_rng(7)
    y = (0.8 * np.sin(2 * np.pi * t / 9.5 + 0.3) + 0.5 * np.sin(2 * np.pi * t / 7.1 + 1.0)
         + 0.3 * np.sin(2 * np.pi * t / 12.3 + 2.0)
         + 0.01 * rng.standard_normal(t.size).cumsum() + 0.05 * rng.standard_normal(t.size))
    leads = np.arange(0.0, 10.01, 0.5)
    with single_threaded_blas():
        info = blas_info()
        cold = [SineSummationPredictor().fit(y[k:k + window], fs).predict(leads).tolist()
                for k in range(0, y.size - window + 1, 50)]
        p = SineSummationPredictor().fit(y[:window], fs)
        warm = [p.predict(leads).tolist()]
        for k in range(window, y.size - step + 1, step):
            warm.append(p.update(y[k:k + step]).predict(leads).tolist())
        q = SineSummationPredictor(warm_start="last_refit", refit_interval_s=5.0)
        q.fit(y[:window], fs)
        anchored, refits = [q.predict(leads).tolist()], []
        for k in range(window, y.size - step + 1, step):
            anchored.append(q.update(y[k:k + step]).predict(leads).tolist())
            refits.append(q.n_full_fits_)
    print(json.dumps({"blas": info, "cold": cold, "warm": warm, "anchored": anchored,
                      "refits": refits, "scale": float(np.ptp(y))}))
""")


def _run_kernel(kernel: str) -> dict:
    env = dict(os.environ, **{CORETYPE_VARIABLE: kernel})
    out = subprocess.run([sys.executable, "-c", _CHILD], env=env, cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    if out.returncode != 0:
        pytest.skip(f"{CORETYPE_VARIABLE}={kernel}: the subprocess failed (a kernel this CPU "
                    f"cannot run?): {out.stderr.strip()[-300:]}")
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def kernel_runs() -> dict[str, dict]:
    if blas_info()["vendor"] != "openblas":
        pytest.skip(f"numpy's BLAS is {blas_info()['vendor']!r}, not OpenBLAS: "
                    f"{CORETYPE_VARIABLE} does not apply")
    runs = {k: _run_kernel(k) for k in KERNELS}
    for kernel, run in runs.items():
        got = {p["core_type"] for p in run["blas"]["pools"] if p["vendor"] == "openblas"}
        if got != {kernel}:
            pytest.skip(f"{CORETYPE_VARIABLE}={kernel} not honoured on this CPU/build: "
                        f"OpenBLAS reports kernel(s) {sorted(map(str, got))}")
        assert run["blas"]["coretype_override"] == kernel
    return runs


#: Tolerance on a start-up fit's forecast, relative to the series' range. The two kernels round
#: matrix products differently (about 1e-16 relative); the fit's Levenberg-Marquardt steps on
#: nearly collinear sines amplify that to at most ~1e-8 (measured: median 7e-13, max 5e-8 of the
#: range on 228 windows), while a fit that took another path (another sine set or stopping point)
#: moves the forecast by 1e-3 of the range or more. 1e-6 separates the two with margin both ways.
COLD_RTOL = 1e-6


@pytest.mark.slow
def test_startup_fits_agree_across_kernels(kernel_runs) -> None:
    a, b = (np.array(kernel_runs[k]["cold"]) for k in KERNELS)
    scale = kernel_runs[KERNELS[0]]["scale"]
    assert a.shape == b.shape and a.shape[0] >= 5
    np.testing.assert_allclose(a, b, rtol=0, atol=COLD_RTOL * scale)


def test_warm_updates_diverge_across_kernels_within_the_forecast_envelope(kernel_runs) -> None:
    """Known limitation (docs/benchmarks/blas.md): the warm-started updates carry each fit's
    rounding into the next and amplify it (1e-15 -> 1e-4 of the range within about 10
    updates here; a full refit resets it) until the trackers settle on other frequencies and
    discrete choices (a guard, a merge, a refit, the greedy top-up) go the other way, after
    which they follow different sine sets. Pinned as it is: the first fit
    agrees to rounding, the sequence does not, and both stay inside the range a sane forecast
    of this series has (the predictor's amplitude guards), so the divergence is a different
    forecast, not a failure. If the engine is made kernel-independent, the second assertion
    fails: tighten this test to the start-up tolerance then."""
    a, b = (np.array(kernel_runs[k]["warm"]) for k in KERNELS)
    scale = kernel_runs[KERNELS[0]]["scale"]
    diff = np.abs(a - b).max(axis=1) / scale
    assert diff[0] <= COLD_RTOL
    assert diff.max() > 1e-3, "the warm updates now agree across kernels: tighten this test"
    for f in (a, b):
        assert np.all(np.isfinite(f)) and np.abs(f).max() <= 5 * scale


def test_updates_from_the_last_refit_agree_across_kernels(kernel_runs) -> None:
    """``warm_start="last_refit"`` (issue 24 item 3: the same decisions under two kernels):
    every update starts from the last full fit's frequencies, so no update's rounding is carried
    into the next; with a full fit every 5 s the forecasts of the whole sequence agree to the
    start-up tolerance, and the two trackers refit at the same updates (the same discrete
    path). The default chain (the test above) diverges on the same series."""
    a, b = (np.array(kernel_runs[k]["anchored"]) for k in KERNELS)
    scale = kernel_runs[KERNELS[0]]["scale"]
    assert a.shape == b.shape and a.shape[0] > 20
    np.testing.assert_allclose(a, b, rtol=0, atol=COLD_RTOL * scale)
    refits = [kernel_runs[k]["refits"] for k in KERNELS]
    assert refits[0] == refits[1]
    assert refits[0][-1] >= 5  # the refit interval was honoured (a full fit every 5 s)


def test_blas_line_names_vendor_kernel_threads_and_override():
    from predictor._lib.blas import blas_line

    info = {"vendor": "openblas", "version": "0.3.31", "core_type": "Haswell", "threads": 1,
            "coretype_override": None}
    assert blas_line(info) == "openblas 0.3.31, Haswell kernel, 1 thread"
    info.update(threads=2, coretype_override="Nehalem")
    assert blas_line(info) == ("openblas 0.3.31, Haswell kernel, 2 threads "
                               "(OPENBLAS_CORETYPE=Nehalem)")
    assert blas_line({"vendor": None}) == "no BLAS found"


def test_single_threaded_blas_reaches_numpy_loaded_after_the_import():
    """Entered before numpy is imported (a script's main), the limit still reaches numpy's and
    scipy's BLAS pools."""
    import subprocess
    import sys

    code = ("from predictor._lib.blas import single_threaded_blas, blas_info\n"
            "with single_threaded_blas():\n"
            "    print([p['threads'] for p in blas_info()['pools']])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**__import__("os").environ,
                                          "OPENBLAS_NUM_THREADS": "2"}).stdout
    threads = [int(t) for t in out.strip().strip("[]").split(",") if t.strip()]
    assert threads and all(t == 1 for t in threads), out
