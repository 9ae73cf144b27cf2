"""YAML and JSON documents from files, options and recordings, parsed with a bound on their nesting.

Every reader of a YAML or JSON document goes through here, so each gets the same
refusals in one line: a file that cannot be read or is not UTF-8 text, text that is
not valid YAML (JSON), YAML anchors and aliases (an alias repeats a node, and nested
ones grow exponentially once a tree is walked), and a document nested deeper than
MAX_DEPTH levels. The
depth is checked on the parser's event stream before anything is composed: a
megabyte of ``[`` would otherwise overflow the C stack of libyaml's composer (a
crash, not an exception), and a few thousand levels end Python's composers and
every later walk of the tree in a RecursionError. A file is read only up to
MAX_FILE_BYTES.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError, one_line, shorten

# The deepest nesting a document may have (levels of mappings and sequences). The
# bundled files nest at most 6 deep; rosbag2's QoS offers 3; recording metadata 4.
MAX_DEPTH = 64
# The largest document file read (bytes): the bundled ones are under 10 kB, a tuned
# parameter-set file with its provenance under 100 kB.
MAX_FILE_BYTES = 16 * 1024 * 1024

# libyaml where PyYAML has it: parameter_sets.yaml with its provenance takes 0.2 s to
# parse in pure Python, and a family replay builds one configuration per set.
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_OPENERS = (yaml.SequenceStartEvent, yaml.MappingStartEvent)
_CLOSERS = (yaml.SequenceEndEvent, yaml.MappingEndEvent)


def _check_events(text: str, where: str, error: type[Exception], aliases: bool) -> None:
    """Walk the parser's events (no tree is built): refuse deep nesting, and anchors and aliases unless allowed."""
    depth = 0
    for event in yaml.parse(text, Loader=_LOADER):
        if isinstance(event, _OPENERS):
            depth += 1
            if depth > MAX_DEPTH:
                raise error(f"{_at(where)}nested deeper than {MAX_DEPTH} levels")
        elif isinstance(event, _CLOSERS):
            depth -= 1
        if not aliases and (isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None):
            # an alias repeats a node: nested ones grow exponentially once the tree is walked
            raise error(f"{_at(where)}YAML anchors and aliases (& and *) are not accepted")


def parse_yaml(text: str, where: str, error: type[Exception] = ConfigError, aliases: bool = False) -> Any:
    """The document in `text`; `error` (one line, starting with `where`) if it is not valid YAML, nested
    too deep, or uses anchors and aliases without `aliases` (only a repository tool's own table does)."""
    try:
        _check_events(text, where, error, aliases)
        return yaml.load(text, Loader=_LOADER)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None)
        detail = "; ".join(([f"line {mark.line + 1}"] if mark is not None else [])
                           + ([shorten(" ".join(str(problem).split()), 80)] if problem else []))
        raise error(f"{_at(where)}not valid YAML" + (f" ({detail})" if detail else "")) from None


def parse_json(text: str | bytes, where: str, error: type[Exception] = ConfigError) -> Any:
    """The JSON document in `text`; `error` (one line) if it is not valid JSON or nested deeper than MAX_DEPTH."""
    try:
        tree = json.loads(text)
    except RecursionError:
        raise error(f"{_at(where)}nested deeper than {MAX_DEPTH} levels") from None
    except ValueError as exc:  # JSONDecodeError, and bytes that are not UTF-8
        raise error(f"{_at(where)}not valid JSON ({one_line(exc, 80)})") from None
    if _depth(tree) > MAX_DEPTH:
        raise error(f"{_at(where)}nested deeper than {MAX_DEPTH} levels")
    return tree


def read_text(path: Path, where: str | None = None, error: type[Exception] = ConfigError) -> str:
    """The UTF-8 text of the regular file `path`; `error` naming `where` (default: the path) if it is
    unreadable, not a regular file (a FIFO, a device, a directory), not text or too large."""
    where = str(path) if where is None else where
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused below like any non-file
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        try:
            info = os.fstat(fd)
        except OSError:
            os.close(fd)
            raise
        if not stat.S_ISREG(info.st_mode):  # checked before the descriptor becomes a file object (a directory
            os.close(fd)                    # would refuse that)
            raise error(f"{_at(where)}cannot read (not a regular file)")
        with os.fdopen(fd, "rb") as fh:
            # a buffer of the file's size, not of the bound (allocating 16 MiB costs more than reading a
            # small file); only a file that grew since fstat (or reports no size) is read on, to the bound
            data = fh.read(min(info.st_size, MAX_FILE_BYTES) + 1)
            if len(data) > info.st_size:
                data += fh.read(MAX_FILE_BYTES + 1 - len(data))
    except OSError as exc:
        raise error(f"{_at(where)}cannot read ({exc.strerror or one_line(exc, 80)})") from None
    if len(data) > MAX_FILE_BYTES:
        raise error(f"{_at(where)}larger than {MAX_FILE_BYTES // (1024 * 1024)} MiB")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{_at(where)}not UTF-8 text (byte {exc.start})") from None


def read_yaml(path: Path, where: str | None = None, error: type[Exception] = ConfigError,
              aliases: bool = False) -> Any:
    """The YAML document in the file `path` (see parse_yaml); errors start with `where` (default: the path)."""
    where = str(path) if where is None else where
    return parse_yaml(read_text(path, where, error), where, error, aliases)


def _at(where: str) -> str:
    return f"{where}: " if where else ""


def _depth(tree: Any) -> int:
    """Nesting depth of a parsed tree (a scalar is 0), without recursion."""
    deepest = 0
    stack = [(tree, 0)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, dict):
            children = node.values()
        elif isinstance(node, list):
            children = node
        else:
            continue
        level += 1
        deepest = max(deepest, level)
        if level <= MAX_DEPTH:
            stack.extend((child, level) for child in children)
    return deepest


__all__ = ["MAX_DEPTH", "MAX_FILE_BYTES", "parse_json", "parse_yaml", "read_text", "read_yaml"]
