"""CSV input edges, capped error echo, and generated damage to CSV files through `occupant simulate`."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from helpers import run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from occupant_ros.cli._csvio import read_samples
from occupant_ros.config import parse_override
from occupant_ros.errors import ConfigError, InputError, one_line, quote
from occupant_ros.outputs import TEMP_PREFIX

HEADER = "t,ax,ay,yaw_rate\n"


def rows(n: int, dt: float = 0.001, start: int = 0) -> str:
    return "".join(f"{(start + i) * dt:.6f},{-4.0 if i > n // 3 else 0.0},0.5,0.01\n" for i in range(n))


# --------------------------------------------------------------------------- byte-order mark, wide header
def test_a_byte_order_mark_is_accepted(tmp_path: Path) -> None:
    plain, bom = tmp_path / "plain.csv", tmp_path / "bom.csv"
    plain.write_text(HEADER + rows(50), encoding="utf-8")
    bom.write_text(HEADER + rows(50), encoding="utf-8-sig")
    assert bom.read_bytes()[:3] == b"\xef\xbb\xbf"
    out_plain, out_bom = tmp_path / "a.csv", tmp_path / "b.csv"
    assert run_cli(["simulate", "--input", str(plain), "--output", str(out_plain)])[0] == 0
    code, err = run_cli(["simulate", "--input", str(bom), "--output", str(out_bom)])
    assert code == 0, err
    assert out_bom.read_text() == out_plain.read_text()


def test_a_100004_column_header_is_read_and_its_duplicate_found(tmp_path: Path) -> None:
    extra = [f"c{i}" for i in range(100_000)]
    wide = tmp_path / "wide.csv"
    header = ["t", "ax", "ay", "yaw_rate", *extra]
    zeros = ",".join("0" for _ in extra)
    wide.write_text(",".join(header) + "\n" + "".join(f"{i / 1000},0,0,0,{zeros}\n" for i in range(3)))
    blocks = list(read_samples(wide))
    assert sum(b.shape[0] for b in blocks) == 3
    dup = tmp_path / "dup.csv"
    dup.write_text(",".join([*header[:-1], "ax"]) + "\n")
    with pytest.raises(InputError, match="column 'ax' appears twice"):
        list(read_samples(dup))
    missing = tmp_path / "missing.csv"
    missing.write_text(",".join(extra) + "\n")
    with pytest.raises(InputError, match="missing column 't'") as info:
        list(read_samples(missing))
    assert len(str(info.value)) < 400 + len(str(missing))  # the header is not echoed whole


# --------------------------------------------------------------------------- late errors name file and line
def test_a_gap_late_in_the_file_names_the_file_and_the_line(tmp_path: Path) -> None:
    path = tmp_path / "late_gap.csv"
    # 25,000 rows (beyond one 10,000-row block), then an 11 s gap (max_sample_gap is 10 s) on line 25,002
    path.write_text(HEADER + rows(25_000) + "36.0,0,0,0\n" + "36.001,0,0,0\n")
    code, err = run_cli(["simulate", "--input", str(path), "--output", str(tmp_path / "o.csv")])
    assert code == 2
    assert f"{path}: line 25002, column 't': gap of" in err and "max_sample_gap" in err
    assert not (tmp_path / "o.csv").exists()


def test_time_going_back_late_in_the_file_names_the_line_even_after_a_quoted_newline(tmp_path: Path) -> None:
    path = tmp_path / "back.csv"
    path.write_text("t,ax,ay,yaw_rate,note\n" + '0,0,0,0,"two\nlines"\n'
                    + "".join(f"{i / 1000},0,0,0,x\n" for i in range(1, 15_000)) + "1.0,0,0,0,x\n")
    with pytest.raises(InputError, match=rf"{path}: line 15003, column 't': time 1.0 does not increase"):
        list(read_samples(path))


# --------------------------------------------------------------------------- error echo
BOMB = ("[&a [lol,lol,lol,lol,lol,lol,lol,lol,lol], &b [*a,*a,*a,*a,*a,*a,*a,*a,*a], "
        "&c [*b,*b,*b,*b,*b,*b,*b,*b,*b], &d [*c,*c,*c,*c,*c,*c,*c,*c,*c], &e [*d,*d,*d,*d,*d,*d,*d,*d,*d], "
        "&f [*e,*e,*e,*e,*e,*e,*e,*e,*e], &g [*f,*f,*f,*f,*f,*f,*f,*f,*f], &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]]")


def test_an_alias_bomb_in_set_is_refused_without_expanding(tmp_path: Path) -> None:
    assert 250 < len(BOMB) < 350
    with pytest.raises(ConfigError, match="anchors and aliases"):
        parse_override(f"seat.stiffness={BOMB}")
    with pytest.raises(ConfigError, match="anchors and aliases"):
        parse_override("seat.stiffness=&x 5")
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"),
                         "--set", f"seat.stiffness={BOMB}"])
    assert code == 2 and len(err) < 400 and err.count("\n") == 1, err
    assert parse_override("seat.back_angle_offset=[1, 2, 3]") == ("seat.back_angle_offset", [1, 2, 3])


@pytest.mark.slow
def test_long_values_are_quoted_capped_in_errors(tmp_path: Path) -> None:
    huge = "[" + ",".join(["1"] * 200_000) + "]"
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"),
                         "--set", f"seat.stiffness={huge}"])
    assert code == 2 and err.count("\n") == 1 and len(err) < 500, err[:600]
    assert "…" in err
    bad = tmp_path / "bad.csv"
    bad.write_text(HEADER + "0,0,0,0\n0.001," + "x" * 100_000 + ",0,0\n")
    code, err = run_cli(["simulate", "--input", str(bad), "--output", str(tmp_path / "o.csv")])
    assert code == 2 and "is not a number" in err and len(err) < 500 + len(str(bad))
    assert len(quote("y" * 10**6)) <= 200 and len(quote(list(range(10**6)))) <= 200
    assert len(one_line(ValueError("z " * 10**6))) <= 2000


# --------------------------------------------------------------------------- generated damage to files
GOOD = (HEADER + rows(200)).encode()


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cut=st.integers(0, len(GOOD)), flips=st.lists(st.tuples(st.integers(0, len(GOOD) - 1), st.integers(0, 7)),
                                                    max_size=6))
def test_truncated_and_bit_flipped_csv_never_gives_a_traceback(tmp_path: Path, cut: int,
                                                                flips: list[tuple[int, int]]) -> None:
    data = bytearray(GOOD[:cut])
    for pos, bit in flips:
        if pos < len(data):
            data[pos] ^= 1 << bit
    path = tmp_path / "damaged.csv"
    path.write_bytes(bytes(data))
    out = tmp_path / "out.csv"
    out.write_text("previous result\n")
    code, err = run_cli(["simulate", "--input", str(path), "--output", str(out)])
    assert "Traceback" not in err
    assert code in (0, 2), (code, err)
    if code == 2:
        assert err.count("\n") == 1 and "error" in err, err
        assert out.read_text() == "previous result\n"
    else:
        assert out.read_text().startswith("t,head_x")
    assert not [p for p in os.listdir(tmp_path) if p.startswith(TEMP_PREFIX)]


def test_a_huge_bad_option_value_is_echoed_capped(tmp_path: Path) -> None:
    code, err = run_cli(["simulate", "--manoeuvre", "braking", "--output", str(tmp_path / "o.csv"),
                         "--model", "q" * 1_000_000])
    assert code == 2 and err.count("\n") == 1 and len(err) <= 2100 and "invalid choice" in err


@settings(max_examples=80, deadline=None)
@given(key=st.sampled_from(["seat.stiffness", "belt.force_elongation.force", "err.activation_time",
                            "parameters.k_theta1", "numerics.dt", "nonsense"]),
       value=st.one_of(st.text(max_size=400),
                       st.text(alphabet="[]{}&*!,: -.0123456789aeEn|>'\"", max_size=400)))
def test_generated_set_values_give_one_capped_line_or_a_config(key: str, value: str) -> None:
    code, err = run_cli(["simulate", "--print-config", "--set", f"{key}={value}"])
    assert "Traceback" not in err
    assert code in (0, 2), (code, err)
    if code == 2:
        assert err.count("\n") == 1 and len(err) <= 2100, err


# --------------------------------------------------------------------------- record length
def test_the_record_length_bound_is_the_documented_number() -> None:
    from occupant_ros.cli._csvio import MAX_LINE_CHARS

    assert MAX_LINE_CHARS == 1 << 20  # docs/security.md


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(at=st.integers(0, 29), length=st.integers(0, 400), quoted=st.booleans(), header=st.booleans())
def test_a_record_longer_than_the_bound_is_refused_naming_its_line(tmp_path: Path, at: int, length: int,
                                                                  quoted: bool, header: bool) -> None:
    bound = 200
    cell = "1" * length if not quoted else '"' + "1\n" * (length // 2) + '"'
    path = tmp_path / "long.csv"
    body = rows(30).splitlines(keepends=True)
    if header:
        text = HEADER.rstrip("\n") + "," + cell.replace("\n", "") + "\n" + "".join(f"{r.rstrip()},0\n" for r in body)
        line = 1
    else:
        body[at] = body[at].rstrip("\n") + "," + cell + "\n"
        text = HEADER.rstrip("\n") + ",extra\n" + "".join(r if k == at else r.rstrip("\n") + ",0\n"
                                                       for k, r in enumerate(body))
        line = at + 2
    path.write_text(text)
    records = [HEADER.rstrip("\n") + "," + cell.replace("\n", "")] if header else \
        [text.splitlines(keepends=True)[0], body[at]]
    too_long = max(len(r) + (0 if r.endswith("\n") else 1) for r in records) > bound
    try:
        blocks = list(read_samples(path, max_line_chars=bound))
    except InputError as exc:
        message = str(exc)
        assert too_long or "not a number" in message, message
        if too_long:
            assert message.startswith(f"{path}: line {line}") and "longer than 200 characters" in message
            assert "\n" not in message
    else:
        assert not too_long and sum(b.shape[0] for b in blocks) == 30


_READ_IN_A_CHILD = """
import resource, sys
from pathlib import Path
from occupant_ros.cli._csvio import read_samples
from occupant_ros.errors import InputError
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
try:
    list(read_samples(Path(sys.argv[1])))
except InputError as exc:
    print(exc)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def test_a_64_mb_line_is_refused_holding_about_the_bound(tmp_path: Path) -> None:
    import subprocess
    import sys

    path = tmp_path / "wide.csv"
    with open(path, "w") as fh:
        fh.write(HEADER.rstrip("\n") + ",x\n0,0,0,0,")
        for _ in range(64):
            fh.write("7" * (1 << 20))
        fh.write("\n")
    out = subprocess.run([sys.executable, "-c", _READ_IN_A_CHILD, str(path)], capture_output=True, text=True,
                         check=True).stdout.strip().splitlines()
    before, error, peak = int(out[0]), out[1], int(out[2])
    assert error.startswith(f"{path}: line 2: a CSV record longer than {1 << 20}")
    assert peak - before < 32 * 2**20  # the bound in UCS-4 is 4 MB; the whole line would take 64 MB and more
