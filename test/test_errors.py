"""The rules every error line follows: one line, capped, never empty."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from occupant_ros.errors import LINE_LIMIT, QUOTE_LIMIT, one_line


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
