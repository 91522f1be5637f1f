"""The results table's columns are declared once (bench/columns.py): rows are built from the
declaration, the column reference is written from it, and older tables are upgraded by one
step in the reader."""
import csv
import gzip
import json
from pathlib import Path

import pandas as pd
import pytest

from footstep_ltl.bench import columns, harness
from footstep_ltl.bench.table import key_rows, read

ROOT = Path(__file__).resolve().parents[1]
QUAD = str(ROOT / "tests" / "data" / "quad-fixed.toml")


def _header(p: Path) -> list[str]:
    op = gzip.open if p.name.endswith(".gz") else open
    with op(p, "rt", newline="") as fh:
        return next(csv.reader(fh), [])


@pytest.mark.fast
def test_every_column_of_every_saved_table_is_declared():
    """Each run table in results/ (48 of them, written by every version so far) names only
    declared columns, current or retired: the declaration is the whole schema."""
    tables = [p for p in sorted(ROOT.glob("results/**/*.csv*")) if {"case", "status"} <= set(_header(p))]
    assert len(tables) >= 40
    undeclared = {(p.name, c) for p in tables for c in _header(p) if c not in columns.BY_NAME}
    assert not undeclared


@pytest.mark.fast
def test_a_row_is_built_from_the_declaration():
    """Declared order, table_version added; an undeclared column or a mistyped value raises,
    naming it (a planted new column fails here, not in a reader months later)."""
    r = columns.row({"status": "optimal", "case": "c", "objective": 1, "trace": ["R1"], "plan_ok": True})
    assert list(r) == ["case", "status", "objective", "trace", "plan_ok", "table_version"]
    assert r["table_version"] == columns.TABLE_VERSION
    with pytest.raises(ValueError, match="undeclared result column.*new_thing"):
        columns.row({"case": "c", "new_thing": 1})
    with pytest.raises(ValueError, match="undeclared.*polish_cached"):  # retired: no longer written
        columns.row({"polish_cached": True})
    for name, bad in (("objective", "1.0"), ("nodes", 2.5), ("plan_ok", "True"), ("trace", "R1"), ("case", 3),
                      ("nodes", True)):
        with pytest.raises(ValueError, match=f"result column {name} is"):
            columns.row({name: bad})
    assert set(columns.JSON_COLUMNS) >= {"trace", "footsteps", "scenario_data", "incumbent_trace"}
    assert "settings" not in columns.JSON_COLUMNS  # kept as its JSON text: a key column


@pytest.mark.fast
def test_the_column_reference_is_the_declaration():
    page = (ROOT / "docs" / "reference" / "columns.md").read_text()
    assert page == columns.reference(), "run: python -m footstep_ltl.bench.columns > docs/reference/columns.md"


def _suite(tmp_path):
    p = tmp_path / "tiny.toml"
    p.write_text('name = "tiny"\nencodings = ["direct", "direct-tight"]\ntime_limit = 30.0\n'
                 'settings = {"timing/clocktype" = 1, "branching/relpscost/initcand" = 10}\n'
                 f'[[cases]]\nscenario = "{QUAD}"\nhorizons = [5]\n')
    return str(p)


def test_a_version_1_table_is_upgraded_on_reading_and_resumes_without_running_again(tmp_path):
    """Rows of this version carry table_version 2 and JSON settings. The same table rewritten
    as version 1 wrote it (settings as a Python repr in the suite's order, no table_version,
    clock or instance_digest, another lever order, SCIP's infinite root bound) reads as the
    rows of today and resumes with no run; without the upgrade the settings' text would not
    match a run's key and every run would run again."""
    out = tmp_path / "t.csv"
    rows = harness.run_runs(harness.load_suite(_suite(tmp_path)).runs, out, quiet=True)
    assert len(rows) == 2 and all(r["table_version"] == 2 for r in rows)
    raw = pd.read_csv(out, dtype=str, keep_default_na=False)
    assert set(raw["table_version"]) == {"2"}
    assert json.loads(raw["settings"][0]) == {"branching/relpscost/initcand": 10, "timing/clocktype": 1}
    new = read(out)
    keys = key_rows(out)
    v1 = raw.drop(columns=["table_version", "clock", "instance_digest"])
    v1["settings"] = "{'timing/clocktype': 1, 'branching/relpscost/initcand': 10}"
    v1["root_bound"] = "-1e+20"
    v1.to_csv(out, index=False)
    assert key_rows(out) == keys
    old = read(out)
    for col in ("settings", "clock", "instance_digest", "formulation", "objective", "table_version"):
        assert list(old[col]) == list(new[col]), col
    assert old["root_bound"].isna().all()
    assert harness.run_runs(harness.load_suite(_suite(tmp_path)).runs, out, resume=True, quiet=True) == []
    # a version-2 row's settings are not read as a repr: the key is the text as written
    raw.assign(settings="{'timing/clocktype': 1}").to_csv(out, index=False)
    assert len(harness.run_runs(harness.load_suite(_suite(tmp_path)).runs, out, resume=True, quiet=True)) == 2


def test_a_table_of_a_newer_version_or_no_version_is_refused_in_one_line(tmp_path, capsys):
    """A table written by a newer footstep-ltl is not guessed at: report and bench --resume
    refuse it in one line naming it (exit 2), and the table is left as it was; so is a
    table_version that is not a version."""
    from footstep_ltl.cli import main
    out = tmp_path / "t.csv"
    assert main(["bench", _suite(tmp_path), "--out", str(out), "--quiet"]) == 0
    raw = pd.read_csv(out, dtype=str, keep_default_na=False)
    for value, words in (("3", "newer than this footstep-ltl"), ("1.5", "is not a table version"),
                         ("two", "is not a table version")):
        raw.assign(table_version=value).to_csv(out, index=False)
        before = out.read_bytes()
        for argv in (["report", str(out), "--out", str(tmp_path / "rep")],
                     ["bench", _suite(tmp_path), "--out", str(out), "--resume", "--quiet"]):
            capsys.readouterr()
            assert main(argv) == 2, (value, argv[0])
            err = capsys.readouterr().err.strip().splitlines()
            assert len(err) == 1 and str(out) in err[0] and (words in err[0] or "text where numbers" in err[0]), err
            assert out.read_bytes() == before


def test_a_row_the_declaration_refuses_is_that_runs_error_not_a_crash_nor_the_machines(tmp_path, monkeypatch):
    """A part of the program writing an undeclared column (or a value of the wrong type) makes
    its run's row an error, naming the column, in this process as in a pool: the sweep goes
    on, and --resume does not take it for the machine's failure."""
    from footstep_ltl import api
    from footstep_ltl.bench import executor
    from footstep_ltl.bench.runs import Run
    real = api.solve
    monkeypatch.setattr(api, "solve", lambda *a, **k: {**real(*a, **k), "planted_column": 1})
    run = Run(suite="s", case="c", encoding="direct", formulation="tight", repeat=0, solver="scip",
              scenario_data=json.loads(json.dumps(_scenario_data())), time_limit=30.0, relaxation=False)
    row = executor.execute(run)
    assert row["status"] == "error" and "planted_column" in row["message"] and row["table_version"] == 2


def _scenario_data():
    from footstep_ltl.scenario import load
    return load(QUAD).with_(horizon=5, formula="F R4").to_dict()


def test_warm_start_given_as_a_bool_is_written_by_name():
    """The API takes warm_start=True/False; rows and keys name it ("on"/"off"), so a bool
    cannot make a row the declaration refuses."""
    from footstep_ltl.bench.cross import cross
    from footstep_ltl.scenario import load
    res = cross(load(QUAD).with_(horizon=5), formulas=["F R4"], encodings=["direct"], reference=None,
                warm_start=False, quiet=True)
    assert [r["warm_start"] for r in res["rows"]] == ["off"] and res["counts"]["disagree"] == 0


@pytest.mark.fast
def test_no_finite_bound_reads_as_empty_in_every_version():
    """SCIP's infinity (1e20, in older tables) and an infeasible relaxation's inf are no finite
    bound: the reader empties them, and their gaps, whatever the row's version; a finite bound
    stays."""
    import io
    text = ("case,encoding,status,solve_seconds,relaxation_bound,relaxation_gap,root_bound,table_version\n"
            "a,direct,infeasible,1,inf,,1e+20,2\nb,direct,optimal,1,0.5,0.1,0.4,2\nc,direct,optimal,1,-1e+20,3,0.4,\n")
    df = read(io.StringIO(text))
    assert df["relaxation_bound"].isna().tolist() == [True, False, True]
    assert df["root_bound"].isna().tolist() == [True, False, False]
    assert df["relaxation_gap"].isna().tolist() == [True, False, True]


@pytest.mark.fast
def test_a_frame_with_rows_of_version_1_is_upgraded_even_beside_rows_of_version_2():
    frame = pd.DataFrame({"case": ["a", "b"], "settings": ['{"timing/clocktype": 1}', "{'timing/clocktype': 2}"],
                          "clock": ["cpu", None], "table_version": [2, None]})
    up = columns.current(frame)
    assert list(up["settings"]) == ['{"timing/clocktype": 1}', '{"timing/clocktype": 2}']
    assert list(up["clock"]) == ["cpu", "wall"] and list(up["table_version"]) == [2, 2]
    assert columns.current(up) is up


def test_a_suites_settings_are_parameter_values(tmp_path, capsys):
    """A date, a list or a nested table as a setting is refused in one line naming the suite
    (json could not write it, and no solver reads it); branch_priority takes a table of
    integers."""
    from footstep_ltl.cli import main
    for bad in ('{"when" = 1979-05-27}', '{"timing" = {"clocktype" = 1}}', '{"a" = [1, 2]}',
                '{"branch_priority" = {"x" = "high"}}'):
        p = tmp_path / "s.toml"
        p.write_text(f'name = "s"\nencodings = ["direct"]\nsolvers = ["cvxpy:SCIP"]\nsettings = {bad}\n'
                     f'[[cases]]\nscenario = "{QUAD}"\nhorizons = [5]\n')
        capsys.readouterr()
        assert main(["bench", str(p), "--out", str(tmp_path / "t.csv"), "--quiet"]) == 2, bad
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(p) in err[0] and "settings" in err[0], err
    assert not (tmp_path / "t.csv").exists()
