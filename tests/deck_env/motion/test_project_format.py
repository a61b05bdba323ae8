"""The project's NPZ reader (:mod:`deck_env.motion._project_format`): malformed ``.npy`` headers
and the memory bound :data:`~deck_env.motion._project_format.MAX_NPZ_ELEMENTS` (the loader's
real peak, measured with tracemalloc)."""

from __future__ import annotations

import json
import struct
import tracemalloc
import zipfile

import numpy as np
import pytest

from deck_env.motion import MotionRecord, load_motion, save_motion
from deck_env.motion import _project_format as pf


def _meta() -> np.ndarray:
    return np.array([json.dumps({"format": pf.FORMAT_NAME, "version": 1, "fs": 10.0,
                                 "derived": [], "metadata": {"source": "test"}})])


def _npy_bytes(header: str, payload: bytes = b"\0" * 64) -> bytes:
    """A version 1.0 ``.npy`` member whose header text is ``header``, as written."""
    h = header.encode("latin1")
    h += b" " * ((-(10 + len(h) + 1)) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(h)) + h + payload


def _zip(path, members: dict[str, bytes]):
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return path


def _good_npy(a: np.ndarray) -> bytes:
    import io

    buf = io.BytesIO()
    np.lib.format.write_array(buf, a)
    return buf.getvalue()


@pytest.mark.hardening
@pytest.mark.parametrize(
    "member, header, words",
    [("time.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (5,", "TokenError"),
     ("heave_displacement.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': [5",
      "TokenError"),
     ("time.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (5,)} )", "header"),
     ("heave_displacement.npy", "{'descr': '<f8', 'fortran_order': False, 'shape': (-5,), }",
      "negative dimension")],
)
def test_malformed_npy_header_names_the_file_and_member(tmp_path, member, header, words):
    # before: tokenize.TokenError escaped from numpy's header parser
    members = {"metadata.npy": _good_npy(_meta()),
               "time.npy": _good_npy(np.arange(5) / 10.0),
               "heave_displacement.npy": _good_npy(np.zeros(5))}
    members[member] = _npy_bytes(header)
    p = _zip(tmp_path / "hdr.npz", members)
    with pytest.raises(ValueError) as exc:
        load_motion(p)
    msg = str(exc.value)
    assert "hdr.npz" in msg and repr(member) in msg and words in msg, msg


def _arrays(n: int, dofs=("heave",), quantities=("displacement",), dtype=np.float64,
            jitter=False) -> dict[str, np.ndarray]:
    t = np.arange(n) / 10.0
    if jitter:  # within TIME_JITTER_FRACTION of the grid: snapped, a new time array
        t = t + 0.001 * np.sin(np.arange(n))
    out = {"time": t}
    for k, dof in enumerate(dofs):
        for q in quantities:
            out[f"{dof}_{q}"] = (100 * np.sin(0.3 * t + k)).astype(dtype)
    out["metadata"] = _meta()
    return out


@pytest.mark.hardening
@pytest.mark.parametrize("n, dofs", [(1000, ("heave",)), (700, ("heave", "roll", "pitch"))])
def test_the_cap_counts_the_loads_peak_not_the_declared_elements(tmp_path, monkeypatch, n, dofs):
    p = tmp_path / "peak.npz"
    np.savez(p, **_arrays(n, dofs))
    declared = n * (1 + len(dofs))
    # time and the displacements as read, the record's 1 + 3 * dofs arrays, 4 of temporaries
    peak = n * ((1 + len(dofs)) + (1 + 3 * len(dofs)) + 4)
    monkeypatch.setattr(pf, "MAX_NPZ_ELEMENTS", peak - 1)
    assert declared < peak - 1  # before: the cap saw only the declared elements and loaded it
    with pytest.raises(ValueError, match=rf"peak\.npz: loading it would hold up to {peak} "
                                         r"float64 elements at once"):
        load_motion(p)
    monkeypatch.setattr(pf, "MAX_NPZ_ELEMENTS", peak)
    assert load_motion(p).n_samples == n


@pytest.mark.hardening
@pytest.mark.parametrize(
    "n, kw",
    [(200_000, {}),
     (100_000, {"dofs": ("surge", "sway", "heave", "roll", "pitch", "yaw"),
                "dtype": np.float32}),
     (100_000, {"dofs": ("heave", "roll"), "dtype": np.int64, "jitter": True}),
     (60_000, "save_motion")],
)
def test_peak_memory_stays_within_the_stated_bound(tmp_path, n, kw):
    p = tmp_path / "mem.npz"
    if kw == "save_motion":  # every quantity of six DOFs, as the project writes them
        t = np.arange(n) / 10.0
        rec = MotionRecord(t, {d: np.sin(0.2 * t + i) for i, d in enumerate(
            ("surge", "sway", "heave", "roll", "pitch", "yaw"))})
        save_motion(rec, p)
        del rec, t
        arrays, dofs = 19, 6
    else:
        a = _arrays(n, **kw)
        np.savez(p, **a)
        arrays, dofs = len(a) - 1, len(kw.get("dofs", ("heave",)))
        del a
    bound = 8 * pf._npz_peak_elements(n, arrays, dofs)
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        r = load_motion(p)
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    assert r.n_samples == n
    # the stated bound holds (1 MiB for the ZIP buffers, the metadata and Python objects) ...
    assert peak <= bound + 2**20, (peak / 2**20, bound / 2**20)
    # ... and the old one, the declared elements alone, did not
    assert peak > 8 * n * arrays * 1.5, (peak / 2**20, 8 * n * arrays / 2**20)


def test_the_bound_is_two_gib():
    assert pf.MAX_NPZ_ELEMENTS * 8 == 2 * 2**30
    # a full six-DOF record as save_motion writes it: 19 arrays
    assert pf._npz_peak_elements(6_391_320, 19, 6) <= pf.MAX_NPZ_ELEMENTS
    assert pf._npz_peak_elements(6_391_321, 19, 6) > pf.MAX_NPZ_ELEMENTS
