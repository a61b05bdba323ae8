import argparse

import numpy as np
import pytest

from agents.cli import main
from deck_env.motion import load_motion, synthesize


def test_synth_then_info_csv(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    argv = ["synth", "--condition", "moderate", "--duration", "120", "-o", "moderate.csv"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "wrote moderate.csv" in out and "heave" in out and "deck point x=-60" in out
    rec = load_motion(tmp_path / "moderate.csv")
    ref = synthesize("moderate", 0, duration=120.0)
    assert rec.fingerprint() == ref.fingerprint()
    assert main(["info", "moderate.csv"]) == 0
    out = capsys.readouterr().out
    for dof in ("surge", "sway", "heave", "roll", "pitch", "yaw"):
        assert dof in out
    assert "vz RMS" in out
    z_rms = np.sqrt(np.mean(ref.point_motion(-60.0, 0.0).z ** 2))
    assert f"z  RMS {z_rms:.3f} m" in out


def test_synth_options_npz_and_point(tmp_path, capsys):
    p = tmp_path / "rec.npz"
    argv = ["synth", "--condition", "high", "--realization", "3", "--duration", "60",
            "--fs", "10", "--hull", "cvn", "--speed-kn", "10", "--heading-deg", "150",
            "--seed", "7", "-o", str(p)]
    assert main(argv) == 0
    rec = load_motion(p)
    m = rec.metadata
    assert (m.condition, m.realization, m.hull, m.speed_kn, m.heading_deg) == (
        "high", 3, "cvn", 10.0, 150.0)
    assert rec.fs == 10.0 and m.extra["seed"] == 7
    capsys.readouterr()
    assert main(["info", str(p), "--point=-30,2"]) == 0
    assert "deck point x=-30 m, y=2 m" in capsys.readouterr().out


def test_synth_sea_model(tmp_path, capsys):
    for sea in ("short-crested", "long-crested"):
        p = tmp_path / f"{sea}.npz"
        assert main(["synth", "--duration", "30", "--sea", sea, "-o", str(p)]) == 0
        rec = load_motion(p)
        assert rec.metadata.extra["sea"] == sea
        assert rec.fingerprint() == synthesize("moderate", 0, duration=30.0, sea=sea).fingerprint()
    with pytest.raises(SystemExit):
        main(["synth", "--sea", "choppy", "-o", str(tmp_path / "x.csv")])
    assert "invalid choice: 'choppy'" in capsys.readouterr().err


def test_info_foreign_file_with_column_map(tmp_path, capsys):
    p = tmp_path / "f.csv"
    p.write_text("Rolling,Pitching\n1,2\n2,3\n3,1\n0,0\n")
    assert main(["info", str(p), "--columns", "roll=Rolling,pitch=Pitching", "--fs", "1"]) == 0
    out = capsys.readouterr().out
    assert "roll" in out and "no deck-point figures" in out


def test_cli_errors_are_clean(tmp_path, capsys):
    assert main(["info", str(tmp_path / "missing.csv")]) == 2
    assert "no such motion file" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["synth", "--condition", "calm", "-o", str(tmp_path / "x.csv")])
    assert "invalid choice: 'calm'" in capsys.readouterr().err
    assert not (tmp_path / "x.csv").exists()
    with pytest.raises(SystemExit):
        main(["info", "x.csv", "--point", "abc"])


def test_synth_realizations_of_every_split(tmp_path, capsys):
    p = tmp_path / "val.npz"
    assert main(["synth", "--realization", "6", "--duration", "30", "-o", str(p)]) == 0
    rec = load_motion(p)
    assert rec.metadata.realization == 6
    assert rec.fingerprint() == synthesize("moderate", 6, duration=30.0).fingerprint()
    capsys.readouterr()
    assert main(["synth", "--realization", "14", "--duration", "30", "-o", str(p)]) == 0
    capsys.readouterr()
    for bad in ("15", "-1", "two"):
        with pytest.raises(SystemExit):
            main(["synth", "--realization", bad, "-o", str(tmp_path / "x.csv")])
        err = capsys.readouterr().err
        assert "--realization" in err and "0-14" in err and repr(bad) in err
        assert "train 0-2; validation 5-6, 11-14; test 3-4, 7-10" in err
    assert not (tmp_path / "x.csv").exists()
    # the library keeps accepting any non-negative realization
    assert synthesize("moderate", 12, duration=10.0).metadata.realization == 12


def test_synth_help_names_the_realizations(capsys):
    with pytest.raises(SystemExit):
        main(["synth", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "wave realization 0-14" in out and "5, 6, 11-14 validation" in out


def _loader_parser():
    from agents.commands.motion import add_loader_flags

    parser = argparse.ArgumentParser()
    add_loader_flags(parser)
    return parser


def test_loader_options_parse_the_flags():
    from agents.commands.motion import loader_options

    args = _loader_parser().parse_args(
        ["--columns", "time=t, heave=Heave (m),roll=3", "--units", "heave=ft,angle=rad",
         "--frame", "ned", "--decimal", ",", "--fs", "2"])
    assert loader_options(args) == {
        "columns": {"time": "t", "heave": "Heave (m)", "roll": 3},
        "units": {"heave": "ft", "angle": "rad"}, "fs": 2.0, "frame": "ned", "decimal": ",",
        **_TEXT_DEFAULTS}
    args = _loader_parser().parse_args(["--units", "deg", "--frame", "heave=-1,sway=+1"])
    assert loader_options(args) == {"columns": None, "units": "deg", "fs": None,
                                    "frame": {"heave": -1, "sway": 1}, "decimal": "auto",
                                    **_TEXT_DEFAULTS}
    # a parser without the flags gets the loader's defaults
    assert loader_options(argparse.Namespace()) == {
        "columns": None, "units": None, "fs": None, "frame": "project", "decimal": "auto",
        **_TEXT_DEFAULTS}


_TEXT_DEFAULTS = {"header": "auto", "skip_rows": 0, "delimiter": None, "resample": False,
                  "max_gap_s": None}


@pytest.mark.parametrize(
    "flag, value, words",
    [("--columns", "heave", ["--columns", "'heave'", "KEY=COLUMN"]),
     ("--columns", "time=t,heaves=z", ["--columns", "'heaves=z'", "unknown column-map key"]),
     ("--columns", "roll=1,Roll=2", ["--columns", "'Roll'", "given twice"]),
     ("--columns", "roll=1,roll.displacement=2", ["--columns", "'roll.displacement'",
                                                  "given twice"]),
     ("--units", "roll=rad,roll.displacement=deg", ["--units", "given twice"]),
     ("--units", "heave=furlong", ["--units", "'heave=furlong'", "unknown unit 'furlong'"]),
     ("--units", "deg,heave=m", ["--units", "'deg'", "KEY=UNIT"]),
     ("--units", "parsec", ["--units", "'parsec'", "unknown unit"]),
     ("--units", "rudder=deg", ["--units", "'rudder=deg'", "units given for 'rudder'"]),
     ("--frame", "up", ["--frame", "'up'", "unknown frame"]),
     ("--frame", "heave=2", ["--frame", "'heave=2'", "+1 or -1"]),
     ("--frame", "heave.velocity=-1", ["--frame", "'heave.velocity=-1'", "per DOF"])],
)
def test_loader_options_errors_name_the_flag_and_item(flag, value, words):
    from agents.commands.motion import loader_options

    with pytest.raises(ValueError) as exc:
        loader_options(_loader_parser().parse_args([flag, value]))
    assert all(w in str(exc.value) for w in words), str(exc.value)


def test_info_passes_loader_flags(tmp_path, capsys):
    from deck_env.motion.summary import format_summary, summarize

    p = tmp_path / "ship.csv"
    rows = "".join(f"{i},5;{0.1 * i:.1f};{(-1) ** i * 0.5:.1f};9\n".replace(".", ",")
                   for i in range(40))
    p.write_text("t;z;phi;rudder\n" + rows)
    argv = ["info", str(p), "--columns", "time=0,heave=z,roll=phi", "--units",
            "heave=ft,roll=rad", "--frame", "ned", "--decimal", ","]
    assert main(argv) == 0
    out = capsys.readouterr().out
    rec = load_motion(p, columns={"time": 0, "heave": "z", "roll": "phi"},
                      units={"heave": "ft", "roll": "rad"}, frame="ned", decimal=",")
    np.testing.assert_allclose(rec.displacement("heave")[:3], [-0.0, -0.03048, -0.06096])
    assert out.strip() == format_summary(summarize(rec)).strip()


def test_info_prints_loader_warnings_and_errors(tmp_path, capsys):
    p = tmp_path / "w.csv"
    p.write_text("time,heave,Rudder\n0,1,5\n1,2,5\n2,1,5\n")
    assert main(["info", str(p)]) == 0
    err = capsys.readouterr().err
    assert "deck-landing info: warning:" in err and "'Rudder'" in err and "w.csv" in err
    assert main(["info", str(p), "--units", "heave=furlong"]) == 2
    err = capsys.readouterr().err
    assert "deck-landing info: error: --units: item 'heave=furlong'" in err
    q = tmp_path / "h.csv"
    q.write_text("t,Heave [ft]\n0,1\n1,2\n")
    assert main(["info", str(q), "--units", "heave=m"]) == 2
    err = capsys.readouterr().err
    assert "'Heave [ft]'" in err and "'ft'" in err and "'m'" in err
    with pytest.raises(SystemExit):
        main(["info", str(q), "--decimal", ";"])
    assert "--decimal" in capsys.readouterr().err


# ------------------------------------------------------------------ issue 25: loader flags
@pytest.mark.parametrize(
    "argv, out",
    [(["--header", "no", "--skip-rows", "2", "--delimiter", "whitespace", "--resample",
       "--max-gap-s", "0.5"],
      {"header": None, "skip_rows": 2, "delimiter": "whitespace", "resample": True,
       "max_gap_s": 0.5}),
     (["--header", "yes", "--delimiter", "tab"], {"header": True, "delimiter": "\t"}),
     (["--header", "auto", "--delimiter", ";", "--skip-rows", "0"], {"delimiter": ";"}),
     (["--delimiter", "\\t", "--resample"], {"delimiter": "\t", "resample": True}),
     (["--delimiter", "pipe"], {"delimiter": "|"}), (["--delimiter", "auto"], {}),
     (["--columns", "time=0,heave=+2,roll=11"], {"columns": {"time": 0, "heave": 2, "roll": 11}})],
)
def test_loader_options_text_flags(argv, out):
    from agents.commands.motion import loader_options

    got = loader_options(_loader_parser().parse_args(argv))
    want = {"columns": None, "units": None, "fs": None, "frame": "project", "decimal": "auto",
            **_TEXT_DEFAULTS, **out}
    assert got == want


@pytest.mark.parametrize(
    "argv, words",
    [(["--delimiter", "ws"], ["--delimiter", "'ws'", "whitespace"]),
     (["--delimiter", ",", "--decimal", ","], ["--delimiter", "cannot both hold"]),
     (["--max-gap-s", "2"], ["--max-gap-s", "without --resample"]),
     (["--max-gap-s", "-1", "--resample"], ["--max-gap-s", "max_gap_s"]),
     (["--columns", "time=0,heave=-1"], ["--columns", "'heave=-1'", "0 or more"])],
)
def test_loader_options_text_flag_errors(argv, words):
    from agents.commands.motion import loader_options

    with pytest.raises(ValueError) as exc:
        loader_options(_loader_parser().parse_args(argv))
    assert all(w in str(exc.value) for w in words), str(exc.value)


def test_columns_digits_other_than_ascii_are_names():
    from agents.commands.motion import loader_options

    # before: "\u00b2".isdigit() made int("\u00b2") raise a bare "invalid literal" error
    args = _loader_parser().parse_args(["--columns", "time=0,heave=\u00b2,roll=\u0663"])
    assert loader_options(args)["columns"] == {"time": 0, "heave": "\u00b2", "roll": "\u0663"}


@pytest.mark.parametrize("flag, value", [("--skip-rows", "-1"), ("--skip-rows", "two"),
                                         ("--header", "maybe")])
def test_bad_text_flags_are_argparse_errors(flag, value, capsys):
    with pytest.raises(SystemExit):
        _loader_parser().parse_args([flag, value])
    assert flag in capsys.readouterr().err


def test_help_says_numeric_columns_are_indices(capsys):
    with pytest.raises(SystemExit):
        main(["info", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "0-based column index" in out and "without a header line" in out
    for flag in ("--header", "--skip-rows", "--delimiter", "--resample", "--max-gap-s"):
        assert flag in out
    assert "any run of spaces and tabs" in out and "never bridged" in out


def test_info_reads_headerless_and_odd_files(tmp_path, capsys):
    t = np.arange(40) * 0.1
    rows = "".join(f"{a:.1f} \t{b:.6f}\t {c:.6f}\n" for a, b, c in
                   zip(t, np.sin(t), np.cos(t), strict=True))
    p = tmp_path / "sim.out"
    p.write_text("Simulation output, run 3\nHs = 4 m\n" + rows)
    argv = ["info", str(p), "--skip-rows", "2", "--header", "no", "--delimiter", "whitespace",
            "--columns", "time=0,heave=1,roll=2"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    ref = load_motion(p, skip_rows=2, header=None, delimiter="whitespace",
                      columns={"time": 0, "heave": 1, "roll": 2})
    assert ref.n_samples == 40
    from deck_env.motion.summary import format_summary, summarize

    assert out.strip() == format_summary(summarize(ref)).strip()
    # a plain headerless CSV: numeric --columns values are indices
    q = tmp_path / "plain.csv"
    q.write_text("".join(f"{a:.1f},{b:.6f}\n" for a, b in zip(t, np.sin(t), strict=True)))
    assert main(["info", str(q), "--columns", "time=0,heave=1"]) == 0
    capsys.readouterr()
    # a first row with an odd field is an error naming it, not a header
    odd = tmp_path / "odd.csv"
    odd.write_text("0.0,NA\n" + "".join(f"{a:.1f},{b:.6f}\n" for a, b in
                                          zip(t[1:], np.sin(t[1:]), strict=True)))
    assert main(["info", str(odd), "--columns", "time=0,heave=1"]) == 2
    err = capsys.readouterr().err
    assert "line 1 is data, not a header" in err and "'NA'" in err and "column 1" in err


def test_info_resample_refuses_gaps(tmp_path, capsys):
    t = np.concatenate([np.arange(20) * 0.1 + 0.01 * (np.arange(20) % 3 == 1),
                        2.0 + np.arange(20) * 0.1])
    t[25] += 0.04  # irregular beyond snapping
    p = tmp_path / "irr.csv"
    p.write_text("t,heave\n" + "".join(f"{float(a)!r},{float(np.sin(a))!r}\n" for a in t))
    assert main(["info", str(p)]) == 2
    assert "resample=True" in capsys.readouterr().err
    assert main(["info", str(p), "--resample"]) == 0
    capsys.readouterr()
    gap = tmp_path / "gap.csv"
    tg = np.concatenate([t[:20], t[20:] + 5.0])
    gap.write_text("t,heave\n" + "".join(f"{float(a)!r},{float(np.sin(a))!r}\n" for a in tg))
    assert main(["info", str(gap), "--resample"]) == 2
    err = capsys.readouterr().err
    assert "gap" in err and "line 21" in err and "line 22" in err
    assert main(["info", str(gap), "--resample", "--max-gap-s", "6"]) == 0


@pytest.mark.parametrize("point", ["nan,0", "0,inf", "-inf,1", "nan,nan"])
def test_info_point_must_be_finite(point, capsys):
    with pytest.raises(SystemExit):
        main(["info", "x.csv", f"--point={point}"])
    err = capsys.readouterr().err
    assert "--point" in err and "finite" in err and repr(point) in err


@pytest.mark.parametrize("sep", [";", "\t", " "])
def test_decimal_comma_files_without_the_flag(tmp_path, sep, capsys):
    t = np.arange(30) * 0.5
    rows = "".join(sep.join(f"{v:.3f}".replace(".", ",") for v in (a, np.sin(a))) + "\n"
                   for a in t)
    p = tmp_path / "eu.txt"
    p.write_text(sep.join(["time", "heave"]) + "\n" + rows)
    assert main(["info", str(p)]) == 0  # recognised without --decimal
    capsys.readouterr()
    assert main(["info", str(p), "--decimal", "."]) == 2
    assert "decimal" in capsys.readouterr().err
    c = tmp_path / "eu.csv"
    c.write_text("time,heave\n" + "".join(f"{a:.1f},{np.sin(a):.3f}\n".replace(".", ",")
                                          for a in t))
    assert main(["info", str(c)]) == 2
    assert "decimal comma in a comma-delimited file" in capsys.readouterr().err


def test_evaluate_records_get_the_text_flags(tmp_path, capsys):
    t = np.arange(60) * 0.1
    body = "".join(f"{a:.1f}\t {np.sin(a):.6f}\n" for a in t)
    (tmp_path / "v.txt").write_text("free text\n" + body)
    (tmp_path / "t.txt").write_text("free text\n" + body + "6.0\t NA\n")
    argv = ["evaluate", "--records", f"validation={tmp_path / 'v.txt'}", "--records",
            f"test={tmp_path / 't.txt'}", "--skip-rows", "1", "--header", "no", "--delimiter",
            "whitespace", "--columns", "time=0,heave=1"]
    assert main(argv) == 2  # v.txt loads with the flags; t.txt's bad line is named
    err = capsys.readouterr().err
    assert "t.txt" in err and "'NA' at line 62" in err, err
