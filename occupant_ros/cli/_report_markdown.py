"""Literal Markdown for the replay report: text and code spans that no recording, file or set name
can break out of, number cells, and the anchors of the report's headings."""

from __future__ import annotations

import math
import re


def fmt(value: float | None, scale: float = 1.0, digits: int = 1) -> str:
    """A number cell: `value` times `scale` with `digits` decimals, or a dash if there is none."""
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value * scale:.{digits}f}"


# Markdown characters that would start markup or end a table cell in text we did not write
_MARKUP = re.compile(r"([\\`*_\[\]<>|~#])")


def md_text(value: object) -> str:
    """`value` as literal Markdown text on one line: recording metadata, file and set names
    cannot break a table or add markup (links, HTML, emphasis)."""
    return _MARKUP.sub(r"\\\1", " ".join(str(value).split()))


def fence(text: str, at_least: int = 1) -> str:
    """Backticks that can fence `text`: more than its longest run of them, and at least `at_least`."""
    return "`" * max(at_least, max((len(run) for run in re.findall(r"`+", text)), default=0) + 1)


def md_code(value: object) -> str:
    """`value` as a Markdown code span on one line, fenced by more backticks than it holds;
    a pipe is escaped, since GFM ends a table cell at a pipe even inside a code span."""
    text = " ".join(str(value).split()).replace("|", "\\|")
    ticks = fence(text)
    pad = " " if text.startswith("`") or text.endswith("`") else ""
    return f"{ticks}{pad}{text}{pad}{ticks}"


def anchor(name: str) -> str:
    """The anchor GitHub gives the heading `name` (the report's recordings are headed by their names)."""
    return name.lower().replace(" ", "-")


__all__ = ["anchor", "fence", "fmt", "md_code", "md_text"]
