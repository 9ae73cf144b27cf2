"""occupant sweep: summaries, cases, designs, partitions, resume, faults, results."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from occupant_ros.cli import main
from occupant_ros.cli._csvio import read_samples
from occupant_ros.config import load_model_config
from occupant_ros.errors import ConfigError
from occupant_ros.model import SAMPLE_FIELDS, SUMMARY_FIELDS, Sample, SampleError, Stepper, Summary
from occupant_ros.model.manoeuvres import braking, combined, lane_change
from occupant_ros.sweep import (
    DesignSource,
    Plan,
    Progress,
    execute,
    make_settings,
    open_cases,
    parse_design,
)

SMALL = {"seed": 5, "length": 1.5, "rate": 500.0,
         "fixed": {"manoeuvre": "combined", "onset": 0.2, "duration": 1.0},
         "grid": {"severity_g": [0.5, 1.1]},
         "random": {"draws": 4, "lateral_share": {"uniform": [0.0, 1.0]},
                    "crash_time": {"uniform": [0.6, 1.2]}, "occupant": {"choice": ["driver", "passenger"]}}}


def same_bits(a: pa.Table, b: pa.Table) -> None:
    """Equal tables, float columns bit for bit (NaN included)."""
    assert a.schema.equals(b.schema)
    assert a.num_rows == b.num_rows
    for name in a.column_names:
        x, y = a.column(name), b.column(name)
        if pa.types.is_floating(x.type):
            xb = x.to_numpy(zero_copy_only=False).view(np.int64)
            yb = y.to_numpy(zero_copy_only=False).view(np.int64)
            assert np.array_equal(xb, yb), name
        else:
            assert x.to_pylist() == y.to_pylist(), name


def small_plan(partition: int = 3, tree: dict | None = None, **kw) -> Plan:
    settings = make_settings("double", kw.get("sets"), False, kw.get("occupants", ["passenger"]),
                             kw.get("belts", ["standard"]), ["lhd"], {})
    return Plan(DesignSource(parse_design(tree or SMALL)), settings, partition)


def quiet(n: int) -> Progress:
    return Progress(n, io.StringIO())


# --- summaries inside the compiled loop -------------------------------------------------
def test_summaries_are_the_reduction_of_run_bit_for_bit():
    cfgs = [load_model_config(belt="err", overrides={"err.activation_time": 0.8}),
            load_model_config(parameter_set="DA", occupant="driver")]
    st_ = Stepper(cfgs)
    runs = [combined(length=3.0, rate=500.0), braking(severity_g=0.9, length=2.5, rate=1000.0),
            lane_change(severity_g=0.7, length=3.0, rate=200.0)]
    flat = np.concatenate(runs)
    ends = np.cumsum([len(r) for r in runs])
    bounds = np.column_stack([ends - [len(r) for r in runs], ends])
    # runs may share samples: the first run again under the other configuration
    bounds = np.vstack([bounds, bounds[:1]])
    lane = np.array([0, 1, 1, 1])
    crash = np.array([1.2345, math.nan, 1.5, 0.0])
    got = st_.summarize(flat, bounds, lane, crash)
    assert np.array_equal(got, st_.summarize(flat, bounds, lane, crash, parallel=False), equal_nan=True)
    for i, (b, ln) in enumerate(zip(bounds, lane)):
        s = flat[b[0]:b[1]]
        res = Stepper(cfgs[ln]).run(s)
        row = dict(zip(SUMMARY_FIELDS, got[i]))
        for name, series in (("head", res.head[0]), ("chest", res.chest[0]), ("t1", res.t1[0])):
            x, y = series[:, 0], series[:, 1]
            r = np.sqrt(x * x + y * y)  # the summary's definition of the resultant
            kx, ky, kr = np.argmax(np.abs(x)), np.argmax(np.abs(y)), np.argmax(r)
            assert row[f"{name}_x_peak"] == x[kx] and row[f"{name}_x_peak_time"] == res.t[kx]
            assert row[f"{name}_y_peak"] == y[ky] and row[f"{name}_y_peak_time"] == res.t[ky]
            assert row[f"{name}_xy_peak"] == r[kr] and row[f"{name}_xy_peak_time"] == res.t[kr]
        assert row["belt_force_peak"] == res.belt_force[0].max()
        locked = res.locked[0]
        assert (row["lock_time"] == res.t[np.argmax(locked)]) if locked.any() else math.isnan(row["lock_time"])
        assert row["diverged"] == 0.0 and row["end_time"] == res.t[-1]
        if math.isnan(crash[i]):
            assert math.isnan(row["head_xy_crash"])
        else:
            hx = np.interp(crash[i], res.t, res.head[0, :, 0])
            hy = np.interp(crash[i], res.t, res.head[0, :, 1])
            assert row["head_x_crash"] == pytest.approx(hx, abs=1e-15)
            assert row["head_xy_crash"] == pytest.approx(math.hypot(hx, hy), abs=1e-15)
    assert got[0, Summary.BELT_FORCE_PEAK] > 100.0  # the ERR run pulled the belt: the check above is not vacuous


def test_summarize_refuses_a_bad_run_by_its_index():
    st_ = Stepper(load_model_config())
    s = braking(length=1.0, rate=100.0)
    flat = np.concatenate([s, s])
    flat[len(s) + 3, Sample.AX] = math.nan
    n = len(s)
    with pytest.raises(SampleError, match="run 1, sample 3: ax is not a finite number"):
        st_.summarize(flat, [[0, n], [n, 2 * n]], [0, 0])
    flat[len(s) + 3, Sample.AX] = 0.0
    flat[5, Sample.T] = flat[4, Sample.T]
    with pytest.raises(SampleError, match="run 0, sample 5: time does not increase"):
        st_.summarize(flat, [[0, n], [n, 2 * n]], [0, 0])
    flat[5, Sample.T] = flat[4, Sample.T] + 0.01
    flat[n:, Sample.T] += 50.0  # run 1 starts afresh: its start is no gap, a gap inside it is
    st_.summarize(flat, [[0, n], [n, 2 * n]], [0, 0])
    flat[n + 7:, Sample.T] += 50.0
    with pytest.raises(SampleError, match="run 1, sample 7: gap of"):
        st_.summarize(flat, [[0, n], [n, 2 * n]], [0, 0])
    flat[n + 7:, Sample.T] -= 50.0
    flat[n + 2, Sample.YAW_ACC] = math.inf
    with pytest.raises(SampleError, match="run 1, sample 2: yaw_acc is infinite"):
        st_.summarize(flat, [[0, n], [n, 2 * n]], [0, 0])


@given(lengths=st.lists(st.integers(2, 6), min_size=1, max_size=4), shared=st.booleans(),
       faults=st.lists(st.tuples(st.integers(0, 23), st.integers(0, 5),
                                 st.sampled_from([math.nan, math.inf, -math.inf, -1.0, 0.0, 5.0])), max_size=3))
def test_summarize_refuses_the_first_run_that_run_refuses_alone(lengths, shared, faults):
    # summarize and run apply model.validity's one rule: whatever the samples, summarize names the
    # first run that Stepper.run refuses on its own, with run's reason
    st_ = Stepper(load_model_config())
    ends = np.cumsum(lengths)
    flat = np.zeros((int(ends[-1]), 6))
    for a, b in zip(ends - lengths, ends):
        flat[a:b, Sample.T] = 3.0 + 0.001 * np.arange(b - a)  # each run on its own time axis
    flat[:, Sample.YAW_ACC] = math.nan
    for row, col, value in faults:
        flat[row % len(flat), col] = value
    bounds = np.column_stack([ends - lengths, ends])
    if shared:  # runs may share rows: the same case for two lanes, or overlapping slices
        bounds = np.concatenate([bounds, bounds[:1], [[0, len(flat)]]])

    def alone(a: int, b: int) -> str | None:
        st_.reset()
        try:
            with np.errstate(all="ignore"):
                st_.run(flat[a:b])
        except SampleError as exc:
            return str(exc)
        return None

    want = next((f"run {r}, {m}" for r, (a, b) in enumerate(bounds.tolist()) if (m := alone(a, b))), None)
    try:
        with np.errstate(all="ignore"):
            st_.summarize(flat, bounds, np.zeros(len(bounds), dtype=np.int64))
        got = None
    except SampleError as exc:
        got = str(exc)
    assert got == want


# --- designs ---------------------------------------------------------------------------
def test_design_cases_depend_only_on_the_design_and_their_index():
    d = parse_design(SMALL)
    assert len(d) == 8
    a = DesignSource(d).batch(0, 8).load()
    b = DesignSource(parse_design(SMALL)).batch(5, 8).load()
    for x, y in zip(a[5:], b):
        assert x.case_id == y.case_id and np.array_equal(x.samples, y.samples, equal_nan=True)
        assert x.meta == y.meta and x.fixed == y.fixed and x.crash_time == y.crash_time
    # common random numbers: draw d is the same at every grid point
    assert a[1].meta["lateral_share"] == a[5].meta["lateral_share"]
    assert a[1].meta["severity_g"] != a[5].meta["severity_g"]
    # the lateral share splits the severity between steering and braking
    c = a[1]
    share, sev = c.meta["lateral_share"], c.meta["severity_g"]
    assert np.max(np.abs(c.samples[:, Sample.AY])) == pytest.approx(share * sev * 9.81, rel=1e-3)
    assert np.max(np.abs(c.samples[:, Sample.AX])) == pytest.approx((1 - share) * sev * 9.81, rel=1e-3)


def _manoeuvre(d, f: dict) -> np.ndarray:
    """What a design's factors f mean (docs/sweep.md), as a call of the public manoeuvre functions."""
    kind = f.get("manoeuvre", "combined")
    kw: dict = dict(length=d.length, rate=d.rate)
    kw.update({k: float(f[k]) for k in ("onset", "duration") if k in f})
    if "rise" in f and kind != "lane-change":
        kw["rise"] = float(f["rise"])
    if kind != "braking":
        kw.update({k: float(f[k]) for k in ("speed",) if k in f})
        if "left_first" in f:
            kw["left_first"] = bool(f["left_first"] >= 0.5)
    if "severity_g" in f:
        kw["severity_g"] = float(f["severity_g"])
    if kind == "combined" and "lateral_share" in f:
        total = float(f.get("severity_g", 0.5))
        kw["severity_g"] = total * float(f["lateral_share"])
        kw["braking_severity_g"] = total * (1.0 - float(f["lateral_share"]))
    s = {"braking": braking, "lane-change": lane_change, "combined": combined}[kind](**kw)
    if "err_time" in f:
        s[:, Sample.ERR] = (s[:, Sample.T] >= float(f["err_time"])).astype(float)
    return s


def _blocks_equal_the_manoeuvre_functions(tree: dict) -> None:
    """A design's generated block against each case's factors through the functions of
    model/manoeuvres.py called one case at a time: the same bits, NaN and signed zeros included."""
    d = parse_design(tree)
    source = DesignSource(d)
    n = len(d)
    for start, stop in ((0, n), (n // 3, n)):  # any slice of the cases gives the same cases
        block = source.batch(start, stop).load_block()
        for k, i in enumerate(range(start, stop)):
            f = d.factors(i)
            with np.errstate(over="ignore"):  # a subnormal ramp time overflows (t - t0) / rise to inf: 1 after the clip
                want = _manoeuvre(d, f)
            a, b = block.bounds[k]
            assert block.samples[a:b].tobytes() == want.tobytes(), (i, f)
            case = d.case(i, len(str(max(n - 1, 0))))
            assert block.ids[k] == case.case_id
            assert {name: col[k] for name, col in block.meta.items()} == dict(case.meta)
            assert {name: col[k] for name, col in block.fixed.items()} == dict(case.fixed)
            assert block.crash_time[k] == case.crash_time or (math.isnan(block.crash_time[k])
                                                              and math.isnan(case.crash_time))
        block.release()


@pytest.mark.parametrize("tree", [
    SMALL,
    {"seed": 3, "length": 2.0, "rate": 250.0,
     "grid": {"manoeuvre": ["braking", "lane-change", "combined"], "rise": [0.0, 0.004, 0.3]},
     "random": {"draws": 3, "onset": {"uniform": [0.0, 2.5]}, "duration": {"uniform": [0.001, 3.0]},
                "left_first": {"uniform": [0.0, 1.0]}, "err_time": {"uniform": [0.0, 2.5]},
                "speed": {"uniform": [0.1, 40.0]}, "severity_g": {"uniform": [0.0, 5.0]},
                "crash_time": {"uniform": [0.0, 2.0]}, "occupant": {"choice": ["driver", "passenger"]}}},
    # ramps and the sine starting exactly on a sample, ending after the last one, shorter than a sample
    {"length": 1.0, "rate": 100.0, "grid": {"manoeuvre": ["braking", "combined", "lane-change"],
                                             "onset": [0.0, 0.25, 0.9, 2.0], "duration": [0.001, 0.5, 0.75]}},
    {"fixed": {"manoeuvre": "braking"}},  # every default
    {"fixed": {"manoeuvre": "combined", "lateral_share": 0.25}},  # the split without a severity
    {"fixed": {"manoeuvre": "lane-change", "severity_g": 0.3}, "grid": {"left_first": [0.0, 0.5, 1.0]},
     "length": 0.5, "rate": 3.0},
])
def test_generated_cases_are_the_manoeuvre_functions_bit_for_bit(tree):
    _blocks_equal_the_manoeuvre_functions(tree)


@given(kind=st.sampled_from(["braking", "lane-change", "combined"]),
       rate=st.sampled_from([10.0, 100.0, 333.0, 1000.0]), length=st.floats(0.05, 3.0),
       lows=st.lists(st.floats(0.0, 1.0), min_size=6, max_size=6),
       widths=st.lists(st.floats(0.0, 2.0), min_size=6, max_size=6),
       share=st.booleans(), err=st.booleans())
def test_any_design_generates_the_manoeuvre_functions_bit_for_bit(kind, rate, length, lows, widths, share, err):
    names = ["severity_g", "onset", "duration", "rise", "speed", "left_first"]
    scale = {"severity_g": 5.0, "onset": 2.0, "duration": 2.0, "rise": 0.5, "speed": 30.0, "left_first": 1.0}
    low = {"duration": 0.001, "speed": 0.1}
    rnd: dict = {"draws": 3}
    for name, lo, w in zip(names, lows, widths):
        a = low.get(name, 0.0) + lo * scale[name]
        b = a + w * scale[name]
        top = {"severity_g": 5.0, "left_first": 1.0}.get(name, math.inf)  # the factors' valid ranges
        a, b = min(a, top), min(b, top)
        rnd[name] = {"uniform": [a, b]}
    if share:
        rnd["lateral_share"] = {"uniform": [0.0, 1.0]}
    if err:
        rnd["err_time"] = {"uniform": [0.0, length]}
    _blocks_equal_the_manoeuvre_functions({"seed": 11, "length": length, "rate": rate,
                                           "fixed": {"manoeuvre": kind}, "random": rnd})


@given(seed=st.integers(0, 2**80), draws=st.integers(1, 3000), index=st.integers(0, 2999),
       ranges=st.lists(st.tuples(st.floats(-1e6, 1e6), st.floats(0.0, 1e6)), min_size=1, max_size=3),
       options=st.integers(1, 3))
def test_random_factors_follow_the_documented_seed_scheme(seed, draws, index, ranges, options):
    # blocks of B = min(draws, 1024) draws from default_rng([seed, block]), factor by factor in name order
    names = ["duration", "onset", "speed"][:len(ranges)]
    rnd: dict = {"draws": draws, "occupant": {"choice": ["driver", "passenger", "driver"][:options]}}
    for name, (a, w) in zip(names, ranges):
        lo = max(a, 0.1) if name in ("duration", "speed") else max(a, 0.0)
        rnd[name] = {"uniform": [lo, lo + w]}
    d = parse_design({"seed": seed, "random": rnd})
    i = index % len(d)
    size = min(draws, 1024)
    rng = np.random.default_rng([seed, (i % draws) // size])
    want = {}
    for name in sorted(rnd.keys() - {"draws"}):
        spec = rnd[name]
        if "uniform" in spec:
            want[name] = float(rng.uniform(*spec["uniform"], size)[(i % draws) % size])
        else:
            want[name] = spec["choice"][int(rng.integers(len(spec["choice"]), size=size)[(i % draws) % size])]
    assert d.factors(i) == want


def test_design_err_time_drives_the_trigger_signal():
    d = parse_design({"fixed": {"manoeuvre": "braking", "err_time": 0.25}, "length": 1.0, "rate": 100.0})
    (c,) = DesignSource(d).batch(0, 1).load()
    t, err = c.samples[:, Sample.T], c.samples[:, Sample.ERR]
    assert np.all(err[t >= 0.25] == 1.0) and np.all(err[t < 0.25] == 0.0)


@pytest.mark.parametrize("tree, match", [
    ({"grid": {"speed": [1.0]}, "bogus": 1}, "unknown key 'bogus'"),
    ({"fixed": {"severity": 1.0}}, "unknown factor 'severity'"),
    ({"fixed": {"severity_g": "high"}}, "severity_g: expected a finite number"),
    ({"grid": {"onset": []}}, "grid.onset: expected a non-empty list"),
    ({"random": {"draws": 3, "onset": {"uniform": [0, 1]}}}, "seed"),
    ({"seed": 1, "random": {"draws": 0}}, "draws"),
    ({"fixed": {"occupant": "pilot"}}, "'pilot' is not one of"),
    ({"fixed": {"lateral_share": 1.5}}, "outside"),
    ({"fixed": {"onset": 1.0}, "grid": {"onset": [1.0]}}, "given twice"),
    ({"seed": 1, "random": {"draws": 2, "occupant": {"uniform": [0, 1]}}}, "numeric factor"),
])
def test_bad_designs_are_refused_naming_the_key(tree, match):
    with pytest.raises(ConfigError, match=match):
        parse_design(tree)


_scalars = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=True),
                     st.text(max_size=5))
_trees = st.recursive(_scalars, lambda c: st.one_of(st.lists(c, max_size=3),
                                                     st.dictionaries(st.sampled_from(
                                                         ["seed", "grid", "fixed", "random", "draws", "onset",
                                                          "severity_g", "uniform", "choice", "occupant", "x"]),
                                                         c, max_size=4)), max_leaves=12)


@given(_trees)
def test_any_design_tree_is_a_design_or_a_config_error(tree):
    try:
        d = parse_design(tree)
    except ConfigError as exc:
        assert "\n" not in str(exc)
        return
    assert len(d) >= 1


_bad_mutations = st.sampled_from([
    ("bogus", 1), ("fixed", {"severity_g": -1.0}), ("fixed", {"manoeuvre": "drift"}),
    ("grid", {"onset": "soon"}), ("random", {"draws": -2}), ("length", 0), ("rate", "fast"),
    ("fixed", {"parameter_set": "ZZ"}),
])


@given(_bad_mutations, st.sampled_from(["", "\t", ": : :", "[unclosed"]))
def test_cli_refuses_a_bad_design_before_any_work(tmp_path_factory, mutation, junk):
    d = tmp_path_factory.mktemp("design")
    tree = yaml.safe_load(yaml.safe_dump(SMALL))
    key, value = mutation
    if isinstance(value, dict):
        tree.setdefault(key, {}).update(value)
    else:
        tree[key] = value
    path = d / "design.yaml"
    path.write_text(yaml.safe_dump(tree) if not junk else junk + yaml.safe_dump(tree), encoding="utf-8")
    out = d / "out"
    err = io.StringIO()
    import contextlib

    with contextlib.redirect_stderr(err):
        rc = main(["sweep", "--design", str(path), "--output", str(out)])
    assert rc == 2
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("occupant sweep: error:")
    assert not out.exists()


@pytest.mark.parametrize("make, match", [
    (lambda d: d / "missing", "no such file or directory"),
    (lambda d: d, "no \\*.csv case files"),
    (lambda d: _write(d / "x.txt", "t,ax\n"), "expected a directory of CSVs"),
    (lambda d: _write(d / "long.csv", "case,t,ax,ay,yaw_rate\n1,0,0,0,0\n"), "missing column 'case_id'"),
    (lambda d: _write(d / "long.parquet", "not parquet"), "not a Parquet file"),
])
def test_cli_refuses_a_bad_cases_path_before_any_work(tmp_path, capsys, make, match):
    cases = make(tmp_path)
    out = tmp_path / "out"
    assert main(["sweep", "--cases", str(cases), "--output", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("occupant sweep: error:")
    import re

    assert re.search(match, err[0])
    assert not out.exists()


def _write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def _csv(path: Path, s: np.ndarray) -> None:
    lines = ["t,ax,ay,yaw_rate,yaw_acc,err"]
    for row in s:
        lines.append(",".join("" if (k >= 4 and math.isnan(v)) else repr(float(v)) for k, v in enumerate(row)))
    # an empty optional field is not a number for the CSV reader: write those columns only when given
    path.write_text("\n".join(_drop_empty(lines)) + "\n", encoding="utf-8")


def _drop_empty(lines: list[str]) -> list[str]:
    rows = [ln.split(",") for ln in lines]
    keep = [k for k in range(len(rows[0])) if all(r[k] != "" for r in rows[1:])]
    return [",".join(r[k] for k in keep) for r in rows]


# --- cases from files --------------------------------------------------------------------
def _cases():
    return {"a": braking(severity_g=0.8, length=1.2, rate=200.0),
            "b": combined(severity_g=0.7, length=1.2, rate=250.0),
            "c": lane_change(severity_g=0.6, length=1.2, rate=200.0)}


def test_directory_and_long_tables_give_the_same_results(tmp_path):
    cases = _cases()
    d = tmp_path / "dir"
    d.mkdir()
    for name, s in cases.items():
        _csv(d / f"{name}.csv", s)
    long = {"case_id": [], **{n: [] for n in SAMPLE_FIELDS[:4]}}
    for name, s in cases.items():
        long["case_id"] += [name] * len(s)
        for k, n in enumerate(SAMPLE_FIELDS[:4]):
            long[n] += list(s[:, k])
    table = pa.table(long)
    pq.write_table(table, tmp_path / "long.parquet", row_group_size=100)
    pacsv.write_csv(table, tmp_path / "long.csv")
    per_case = pa.table({"case_id": ["a", "c"], "crash_time": [0.7, 0.9], "test_speed": [50.0, 60.0]})
    pacsv.write_csv(per_case, tmp_path / "per_case.csv")
    settings = make_settings("double", None, False, ["passenger"], ["standard"], ["lhd"], {})
    tables = []
    for src in ("dir", "long.parquet", "long.csv"):
        source = open_cases(tmp_path / src, read_samples, tmp_path / "per_case.csv")
        out = tmp_path / f"out-{src}"
        execute(Plan(source, settings, 2), out, progress=quiet(3))
        tables.append(pq.read_table(out / "results.parquet"))
    same_bits(tables[0], tables[1])
    same_bits(tables[0], tables[2])
    r = tables[0].to_pylist()
    assert [x["case_id"] for x in r] == ["a", "b", "c"]
    assert r[0]["excursion_basis"] == "impact" and r[1]["excursion_basis"] == "peak"
    assert r[2]["test_speed"] == 60.0 and math.isnan(r[1]["test_speed"])
    assert r[1]["n_samples"] == len(cases["b"])


def test_a_gap_over_max_sample_gap_fails_its_case_the_same_way_from_a_design_or_files(tmp_path):
    # a design's block knows its time step (no scan of the samples); files are scanned: the same reason
    settings = make_settings("double", None, False, ["passenger"], ["standard"], ["lhd"],
                             {"numerics.max_sample_gap": 0.003})
    tree = {"length": 0.2, "rate": 250.0, "grid": {"manoeuvre": ["braking", "combined"]}}  # steps of 4 ms
    design = DesignSource(parse_design(tree))
    d = tmp_path / "cases"
    d.mkdir()
    for c in design.batch(0, 2).load():
        _csv(d / f"{c.case_id}.csv", c.samples)
    files = open_cases(d, read_samples)
    for source in (design, files):
        execute(Plan(source, settings, 5), tmp_path / f"out-{type(source).__name__}", progress=quiet(2))
    a, b = (pq.read_table(tmp_path / f"out-{type(s).__name__}" / "results.parquet") for s in (design, files))
    assert a.column("error").to_pylist() == b.column("error").to_pylist() == [
        "sample 1: gap of 0.004 s since the previous sample exceeds numerics.max_sample_gap (0.003 s)"] * 2
    # with the default bound both run
    execute(Plan(design, small_plan().settings, 5), tmp_path / "ok", progress=quiet(2))
    assert pq.read_table(tmp_path / "ok" / "results.parquet").column("error").to_pylist() == [None, None]


def test_bad_cases_are_recorded_and_the_sweep_goes_on(tmp_path, capsys):
    d = tmp_path / "cases"
    d.mkdir()
    good = braking(severity_g=0.8, onset=0.2, duration=0.5, length=1.0, rate=200.0)
    _csv(d / "good.csv", good)
    _csv(d / "other.csv", good)
    text = (d / "good.csv").read_text().splitlines()
    (d / "nan.csv").write_text("\n".join(text[:5] + [text[5].replace(text[5].split(",")[1], "nan", 1)]
                                         + text[6:]) + "\n")
    (d / "backwards.csv").write_text("\n".join(text[:6] + [text[4]] + text[7:]) + "\n")
    _write(tmp_path / "per_case.csv", "case_id,parameter_set\nother,XX\n")
    out = tmp_path / "out"
    rc = main(["sweep", "--cases", str(d), "--case-table", str(tmp_path / "per_case.csv"), "--output", str(out),
               "--progress-interval", "0"])
    assert rc == 3
    err = capsys.readouterr().err
    assert "3 case(s) failed" in err
    rows = {r["case_id"]: r for r in pq.read_table(out / "results.parquet").to_pylist()}
    assert rows["good"]["error"] is None and rows["good"]["head_xy_peak"] > 0.01
    assert "not a finite number" in rows["nan"]["error"]
    assert "does not increase" in rows["backwards"]["error"]
    assert "unknown parameter set 'XX'" in rows["other"]["error"] and rows["other"]["parameter_set"] == "XX"
    assert rows["nan"]["diverged"] is None and math.isnan(rows["nan"]["head_xy_peak"])


# --- partitions, workers, resume ---------------------------------------------------------
def test_results_do_not_depend_on_partitioning(tmp_path):
    tables = []
    for size in (1, 3, 8):
        out = tmp_path / f"p{size}"
        execute(small_plan(size, belts=["standard", "err"]), out, progress=quiet(8))
        tables.append(pq.read_table(out / "results.parquet"))
        assert len(list((out / "partitions").glob("part-*.parquet"))) == math.ceil(8 / size)
    for t in tables[1:]:
        same_bits(tables[0], t)
    rows = tables[0].to_pylist()
    keys = [(r["case_id"], r["parameter_set"], r["variant"]) for r in rows]
    assert keys == sorted(keys) and len(set(keys)) == len(keys) == 16


def test_resume_skips_finished_partitions_and_redoes_broken_ones(tmp_path):
    out = tmp_path / "out"
    first = execute(small_plan(2), out, progress=quiet(8))
    assert (first.computed, first.skipped) == (4, 0)
    reference = pq.read_table(out / "results.parquet")
    (out / "partitions" / "part-00001.parquet").unlink()
    (out / "partitions" / "part-00002.parquet").write_bytes(b"half a file")
    again = execute(small_plan(2), out, progress=quiet(8))
    assert (again.computed, again.skipped) == (2, 2)
    same_bits(reference, pq.read_table(out / "results.parquet"))
    # the same directory with other options is another sweep: refused, nothing touched
    before = sorted(p.stat().st_mtime_ns for p in (out / "partitions").iterdir())
    with pytest.raises(Exception, match="holds a different sweep"):
        execute(small_plan(4), out, progress=quiet(8))
    assert sorted(p.stat().st_mtime_ns for p in (out / "partitions").iterdir()) == before


def test_flags_summary_histogram_and_trajectories(tmp_path, capsys):
    d = tmp_path / "design.yaml"
    d.write_text(yaml.safe_dump(SMALL), encoding="utf-8")
    out = tmp_path / "out"
    assert main(["sweep", "--design", str(d), "--output", str(out), "--threshold", "0.05",
                 "--keep-trajectories", "flagged", "--partition-size", "3"]) == 0
    res = pq.read_table(out / "results.parquet").to_pylist()
    flagged = pacsv.read_csv(out / "flagged.csv").to_pylist()
    expect = [r for r in res if r["head_excursion"] > 0.05]
    assert 0 < len(flagged) == len(expect) < len(res)
    assert [f["case_id"] for f in flagged] == [r["case_id"] for r in expect]
    assert all(r["excursion_basis"] == "impact" and r["head_excursion"] == r["head_xy_crash"] for r in res)
    summary = (out / "summary.txt").read_text()
    assert f"flagged (> 0.05 m): {len(expect)} rows" in summary and summary in capsys.readouterr().out
    assert (out / "excursions.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    files = sorted((out / "trajectories").glob("*.csv"))
    assert len(files) == len(expect)
    # a trajectory is the same run: its peak is the summary's peak
    first = expect[0]
    traj = np.loadtxt(next(f for f in files if f.name.startswith(first["case_id"] + "__")), delimiter=",",
                      skiprows=1)
    assert np.max(np.hypot(traj[:, 1], traj[:, 2])) == pytest.approx(first["head_xy_peak"], abs=1e-9)


def test_progress_bar_on_a_terminal_and_lines_otherwise():
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    clock = iter(range(100)).__next__
    tty = Tty()
    p = Progress(10, tty, clock=lambda: float(clock()))
    p.update(4)
    p.update(6)
    text = tty.getvalue()
    assert text.count("\r[") == 2 and "10/10 cases" in text and "ETA" in text and text.endswith("\n")
    plain = io.StringIO()
    t = [0.0]
    p = Progress(10, plain, interval=5.0, clock=lambda: t[0])
    for _ in range(10):
        t[0] += 1.0
        p.update(1)
    lines = plain.getvalue().splitlines()
    assert "\r" not in plain.getvalue()
    assert lines[0].startswith("occupant sweep: 1/10 cases") and lines[-1].startswith("occupant sweep: 10/10 cases")
    assert len(lines) == 3  # at 1 s, 6 s (5 s later) and the last


_cell = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32), st.integers(-3, 3),
                  st.sampled_from(["", "x", "nan", "1e400", "-0"]))


@given(st.lists(st.tuples(st.sampled_from(["a", "b", "7"]), _cell, _cell, _cell, _cell, _cell), min_size=1,
                max_size=12),
       st.booleans())
def test_any_long_csv_table_gives_cases_or_reasons_never_a_crash(tmp_path_factory, rows, with_err):
    from occupant_ros.errors import InputError
    from occupant_ros.model.validity import samples_problem as sample_problem

    d = tmp_path_factory.mktemp("long")
    header = "case_id,t,ax,ay,yaw_rate" + (",err" if with_err else "")
    lines = [header] + [",".join(str(v) for v in (r if with_err else r[:5])) for r in rows]
    path = d / "long.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    try:
        source = open_cases(path, read_samples)
    except InputError as exc:  # a column that is not numbers: refused whole, one line
        assert "\n" not in str(exc)
        return
    cases = source.batch(0, len(source)).load()
    assert [c.case_id for c in cases] == sorted({str(r[0]) for r in rows})
    for c in cases:
        if c.error is None:
            assert sample_problem(c.samples) is None and np.all(np.diff(c.samples[:, Sample.T]) > 0)
        else:
            assert c.samples is None and "\n" not in c.error


@given(st.dictionaries(st.sampled_from(["crash_time", "parameter_set", "occupant", "extra"]),
                       st.lists(_cell, min_size=2, max_size=2), max_size=3))
def test_any_case_table_is_read_or_refused_in_one_line(tmp_path_factory, columns):
    from occupant_ros.errors import InputError
    from occupant_ros.sweep import read_case_table

    d = tmp_path_factory.mktemp("table")
    names = ["case_id", *columns]
    lines = [",".join(names)] + [",".join([f"c{i}"] + [str(columns[n][i]) for n in columns]) for i in range(2)]
    path = d / "cases.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    try:
        table = read_case_table(path)
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    for i in ("c0", "c1"):
        ct = table.apply(i)["crash_time"]
        assert isinstance(ct, float) and not math.isinf(ct)


# --- hostile input: case ids, designs, damaged partitions -------------------------------
def _sweep_cli(argv: list[str]) -> tuple[int, list[str]]:
    import contextlib

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        rc = main(["sweep", *argv])
    return rc, err.getvalue().strip().splitlines()


def _hostile_ids(kind: str, n: int, at: int) -> pa.Array:
    """n case ids, the one at `at` of the hostile kind (the whole column for a column kind)."""
    good = [f"c{i}" for i in range(n)]
    if kind == "list":
        return pa.array([[i] for i in range(n)])
    if kind == "struct":
        return pa.array([{"a": i} for i in range(n)])
    if kind == "null":
        return pa.array([None if i == at else v for i, v in enumerate(good)], pa.string())
    if kind == "empty":
        return pa.array(["" if i == at else v for i, v in enumerate(good)], pa.string())
    raw = pa.array([b"\xff\xfe" if i == at else v.encode() for i, v in enumerate(good)], pa.binary())
    return raw if kind == "binary" else raw.view(pa.string())  # "string": bytes stored as a string column


_ID_KINDS = st.sampled_from(["list", "struct", "null", "empty", "binary", "string"])


@given(kind=_ID_KINDS, n=st.integers(1, 6), at=st.integers(0, 5), as_case_table=st.booleans())
def test_parquet_case_ids_that_are_no_text_are_refused_in_one_line(tmp_path_factory, kind, n, at, as_case_table):
    at = min(at, n - 1)
    d = tmp_path_factory.mktemp("ids")
    ids = _hostile_ids(kind, n, at)
    zeros = pa.array([0.0] * n)
    hostile = d / "hostile.parquet"
    out = d / "out"
    if as_case_table:
        pq.write_table(pa.table({"case_id": ids, "crash_time": zeros}), hostile)
        cases = d / "cases"
        cases.mkdir()
        _csv(cases / "c0.csv", braking(severity_g=0.5, onset=0.1, duration=0.3, length=0.5, rate=200.0))
        rc, lines = _sweep_cli(["--cases", str(cases), "--case-table", str(hostile), "--output", str(out)])
    else:
        t = pa.array([float(i) for i in range(n)])
        pq.write_table(pa.table({"case_id": ids, "t": t, "ax": zeros, "ay": zeros, "yaw_rate": zeros}), hostile)
        rc, lines = _sweep_cli(["--cases", str(hostile), "--output", str(out)])
    assert rc == 2 and len(lines) == 1 and lines[0].startswith("occupant sweep: error:"), lines
    assert "hostile.parquet" in lines[0] and "case_id" in lines[0]
    if kind not in ("list", "struct"):
        assert f"row {at + 1}:" in lines[0]
    assert not out.exists()


@given(n=st.integers(50_000, 100_000), first=st.floats(0.0, 1.0), late=st.floats(0.9, 1.0))
def test_a_duplicate_case_id_late_in_a_large_case_table_is_found_in_one_pass(tmp_path_factory, n, first, late):
    from occupant_ros.errors import InputError
    from occupant_ros.sweep import read_case_table

    dup_row = max(1, int(late * (n - 1)))
    original = min(int(first * dup_row), dup_row - 1)
    ids = [f"case{i}" for i in range(n)]
    ids[dup_row] = ids[original]
    path = tmp_path_factory.mktemp("dup") / "table.parquet"
    pq.write_table(pa.table({"case_id": ids, "crash_time": np.zeros(n)}), path)
    with pytest.raises(InputError) as exc:
        read_case_table(path)
    assert str(exc.value) == f"{path}: row {dup_row + 1}: case_id '{ids[original]}' appears twice"


@given(partition=st.integers(1, 5000), length=st.floats(1.0, 3600.0), rate=st.floats(100.0, 1e5))
def test_a_design_whose_partition_exceeds_the_memory_bound_is_refused_before_any_work(tmp_path_factory, partition,
                                                                                     length, rate):
    from occupant_ros.sweep._plan import MAX_PARTITION_SAMPLE_BYTES

    if length * rate > 1e7:  # the design's own bound on one case: another refusal
        length = 0.999 * 1e7 / rate  # (1e7 / rate itself can round to just above it)
    tree = {"length": length, "rate": rate, "grid": {"severity_g": [0.3 + 0.1 * i for i in range(8)]},
            "random": {"draws": 1000, "lateral_share": {"uniform": [0.0, 1.0]}}, "seed": 1}
    per_case = int(round(length * rate)) + 1
    need = min(partition, 8000) * per_case * 48
    d = tmp_path_factory.mktemp("big")
    path = d / "design.yaml"
    path.write_text(yaml.safe_dump(tree), encoding="utf-8")
    settings = make_settings("double", None, False, ["passenger"], ["standard"], ["lhd"], {})
    if need <= MAX_PARTITION_SAMPLE_BYTES:
        Plan(DesignSource(parse_design(tree)), settings, partition)  # within the bound: a plan
        return
    out = d / "out"
    rc, lines = _sweep_cli(["--design", str(path), "--output", str(out), "--partition-size", str(partition)])
    assert rc == 2 and len(lines) == 1 and "GiB of samples, more than 1 GiB" in lines[0], lines
    assert not out.exists()


@given(depth=st.integers(65, 20_000), flow=st.booleans())
def test_a_deeply_nested_design_is_refused_in_one_line(tmp_path_factory, depth, flow):
    d = tmp_path_factory.mktemp("deep")
    path = d / "design.yaml"
    path.write_text("grid:\n  severity_g: " + ("[" * depth + "]" * depth if flow else "\n  " + "- " * depth + "1"),
                    encoding="utf-8")
    rc, lines = _sweep_cli(["--design", str(path), "--output", str(d / "out")])
    assert rc == 2 and len(lines) == 1 and "design.yaml" in lines[0] and "nest" in lines[0], lines
    assert not (d / "out").exists()


def _footer_start(data: bytes) -> int:
    return len(data) - 8 - int.from_bytes(data[-8:-4], "little")


@settings(max_examples=15)  # two small sweeps an example
@given(where=st.floats(0.0, 1.0, exclude_max=True), flip=st.integers(1, 255))
def test_a_partition_damaged_in_the_middle_is_recomputed_and_merge_names_it(tmp_path_factory, where, flip):
    from occupant_ros.errors import OutputError
    from occupant_ros.sweep._results import merge, partition_path, schema

    out = tmp_path_factory.mktemp("damaged") / "out"
    plan = small_plan(2)
    execute(plan, out, progress=quiet(8))
    reference = pq.read_table(out / "results.parquet")
    part = partition_path(out, 1)
    good = part.read_bytes()
    data = bytearray(good)
    at = 4 + int(where * (_footer_start(good) - 4))  # between the leading magic and the footer
    data[at] ^= flip
    part.write_bytes(bytes(data))
    sch = schema(tuple(sorted(plan.source.meta_columns.items())))
    try:  # a flip in what no reader uses (a page header's statistics) leaves the data intact
        same_bits(pq.read_table(part, schema=sch, page_checksum_verification=True),
                  pq.read_table(io.BytesIO(good), schema=sch))
        intact = True
    except Exception:  # AssertionError: other values; pyarrow's errors: damage found
        intact = False
    if not intact:  # merging the damaged file as it is names that file
        with pytest.raises(OutputError, match="part-00001.parquet: damaged partition file"):
            merge(out, plan.n_partitions, sch, 0.15)
    again = execute(small_plan(2), out, progress=quiet(8))
    assert again.computed == (0 if intact else 1)
    same_bits(reference, pq.read_table(out / "results.parquet"))


@given(section=st.sampled_from(["fixed", "grid", "random"]), key=st.text(min_size=1, max_size=8),
       value=st.one_of(st.none(), st.integers(), st.text(max_size=4), st.lists(st.integers(), max_size=2)))
def test_any_factor_name_is_echoed_on_one_line(section, key, value):
    try:
        parse_design({section: {key: value}, "seed": 1})
    except ConfigError as exc:
        assert "\n" not in str(exc) and "\r" not in str(exc)
