"""The rules every error line follows: one line, capped, never empty; documents loaded with a depth bound."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.errors import LINE_LIMIT, QUOTE_LIMIT, ConfigError, one_line, quote, quote_names
from occupant_ros.loading import MAX_DEPTH, MAX_FILE_BYTES, parse_json, parse_yaml, read_yaml


@given(text=st.text(max_size=5000), limit=st.integers(min_value=1, max_value=3 * LINE_LIMIT))
def test_one_line_is_one_nonempty_line_within_its_limit(text: str, limit: int) -> None:
    line = one_line(ValueError(text), limit)
    assert line
    assert "\n" not in line and "\r" not in line
    assert len(line) <= limit


def test_a_quoted_library_message_is_cut_at_the_quote_limit_and_says_so() -> None:
    line = one_line(OSError("x" * 10 * QUOTE_LIMIT), QUOTE_LIMIT)
    assert len(line) == QUOTE_LIMIT and line.endswith("…")


def test_the_default_limit_is_the_line_limit() -> None:
    assert len(one_line(RuntimeError("y " * LINE_LIMIT))) == LINE_LIMIT


@given(value=st.one_of(st.text(max_size=400), st.binary(max_size=50), st.integers(), st.floats(),
                       st.lists(st.text(max_size=5), max_size=300)),
       bare=st.booleans())
def test_every_quoted_key_or_value_is_one_line_within_the_quote_limit(value: object, bare: bool) -> None:
    text = quote(value, bare=bare)
    assert text and "\n" not in text and "\r" not in text and len(text) <= QUOTE_LIMIT


def test_a_plain_key_is_echoed_bare_and_anything_else_quoted() -> None:
    assert quote("driver_head_peak", bare=True) == "driver_head_peak"
    assert quote("\n", bare=True) == repr("\n")
    assert quote("a b", bare=True) == "'a b'"
    assert quote("plain") == "'plain'"


def test_a_value_nested_too_deep_for_repr_is_named_by_its_type() -> None:
    deep: list = []
    for _ in range(100_000):
        deep = [deep]
    assert quote(deep) == "<list nested too deep to quote>"


@given(names=st.lists(st.text(max_size=30), max_size=400))
def test_quoted_names_are_one_line_within_the_quote_limit(names: list[str]) -> None:
    text = quote_names(names)
    assert "\n" not in text and "\r" not in text and len(text) <= QUOTE_LIMIT


# --------------------------------------------------------------------------- documents
@given(depth=st.integers(MAX_DEPTH + 1, 200_000), flow=st.booleans(), opener=st.sampled_from("[{"))
def test_a_document_nested_too_deep_is_refused_in_one_line_before_it_is_built(depth: int, flow: bool,
                                                                               opener: str) -> None:
    if flow:
        text = opener * depth
    else:  # block sequences nest two characters a level, on one line
        text = "- " * depth + "1"
    with pytest.raises(ConfigError) as exc:
        parse_yaml(text, "f.yaml")
    # libyaml stops at its own bound (1000 levels) before it hands out an event
    assert str(exc.value) in (f"f.yaml: nested deeper than {MAX_DEPTH} levels",
                              "f.yaml: not valid YAML (line 1; exceeded maximum nesting depth)")


@given(depth=st.integers(MAX_DEPTH + 1, 100_000))
def test_json_nested_too_deep_is_refused_in_one_line(depth: int) -> None:
    with pytest.raises(ConfigError) as exc:
        parse_json("[" * depth + "]" * depth, "meta")
    assert str(exc.value) == f"meta: nested deeper than {MAX_DEPTH} levels"


def test_a_document_at_the_depth_bound_loads() -> None:
    assert parse_yaml("[" * MAX_DEPTH + "]" * MAX_DEPTH, "f") is not None
    assert parse_json("[" * MAX_DEPTH + "]" * MAX_DEPTH, "f") is not None


@given(data=st.binary(min_size=1, max_size=300))
def test_any_bytes_as_a_yaml_file_give_a_tree_or_one_line(tmp_path_factory: pytest.TempPathFactory,
                                                           data: bytes) -> None:
    path = tmp_path_factory.mktemp("bytes") / "f.yaml"
    path.write_bytes(data)
    try:
        read_yaml(path)
    except ConfigError as exc:
        assert str(exc).startswith(str(path)) and "\n" not in str(exc)


def test_a_binary_file_is_not_utf8_text_and_a_large_one_is_refused_unread(tmp_path: Path) -> None:
    binary = tmp_path / "b.yaml"
    binary.write_bytes(b"\x00\xff\xfe" * 10)
    with pytest.raises(ConfigError, match=r"b.yaml: not UTF-8 text \(byte 1\)"):
        read_yaml(binary)
    large = tmp_path / "l.yaml"
    with open(large, "wb") as fh:
        fh.truncate(MAX_FILE_BYTES + 1)
    with pytest.raises(ConfigError, match="larger than 16 MiB"):
        read_yaml(large)


@given(levels=st.integers(1, 40))
def test_anchors_and_aliases_are_refused_before_anything_is_built(levels: int) -> None:
    # the exponential kind: each level names the previous one twice
    text = "a0: &a0 [1]\n" + "".join(f"a{k}: &a{k} [*a{k - 1}, *a{k - 1}]\n" for k in range(1, levels + 1))
    with pytest.raises(ConfigError, match="f: YAML anchors and aliases"):
        parse_yaml(text, "f")


def test_a_fifo_or_a_directory_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    import os

    fifo = tmp_path / "sets.yaml"
    os.mkfifo(fifo)
    for path in (fifo, tmp_path):
        with pytest.raises(ConfigError, match="not a regular file|cannot read"):
            read_yaml(path)


def test_a_text_is_read_whole_up_to_the_bound_whatever_size_fstat_reported(tmp_path: Path) -> None:
    from occupant_ros.loading import read_text

    exact = tmp_path / "exact.yaml"
    exact.write_bytes(b"a" * MAX_FILE_BYTES)
    assert len(read_text(exact)) == MAX_FILE_BYTES  # at the bound: read, not refused
    exact.unlink()
    status = Path("/proc/self/status")  # a regular file whose size is reported as 0
    if not status.is_file() or status.stat().st_size != 0:
        pytest.skip("no /proc file that reports no size on this system")
    text = read_text(status)
    assert text.startswith("Name:") and "\nPid:" in text
