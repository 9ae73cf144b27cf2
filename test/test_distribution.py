"""What the package ships besides its code: licence, changelog, declared dependencies, URLs."""

from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ET

import pytest
from helpers import REPO
from packaging.requirements import Requirement
from test_dependencies import _closure
from test_packaging import _setup_kwargs

import occupant_ros
from occupant_ros.evaluation.corridor import CorridorError, arc_length_corridor

GPL_DISTRIBUTIONS = {"arcgen-python"}


def _manifest() -> ET.Element:
    return ET.parse(REPO / "package.xml").getroot()


def _requirement_names(file: str) -> set[str]:
    lines = (REPO / file).read_text(encoding="utf-8").splitlines()
    return {Requirement(line.split("#", 1)[0]).name.lower() for line in lines if line.split("#", 1)[0].strip()}


def test_the_license_file_is_the_apache_2_license_package_xml_names() -> None:
    assert _manifest().findtext("license") == "Apache-2.0"
    assert ast.literal_eval(_setup_kwargs()["license"]) == "Apache-2.0"
    text = (REPO / "LICENSE").read_text(encoding="utf-8")
    assert "Apache License" in text and "Version 2.0, January 2004" in text
    assert "END OF TERMS AND CONDITIONS" in text


def test_the_changelog_is_in_the_ros_format_and_starts_with_the_package_version() -> None:
    lines = (REPO / "CHANGELOG.rst").read_text(encoding="utf-8").splitlines()
    title = "Changelog for package occupant_ros"
    assert lines[:3] == ["^" * len(title), title, "^" * len(title)]
    # catkin_generate_changelog's sections: "X.Y.Z (YYYY-MM-DD)" underlined with dashes, then "* " items
    sections = [(i, m) for i, line in enumerate(lines)
                if (m := re.fullmatch(r"(\d+\.\d+\.\d+) \((\d{4}-\d{2}-\d{2})\)", line))]
    assert sections, "no version section"
    first, match = sections[0]
    assert match.group(1) == _manifest().findtext("version") == occupant_ros.__version__
    assert lines[first + 1] == "-" * len(lines[first]) and lines[first + 2].startswith("* ")


def test_package_xml_names_website_repository_and_bugtracker() -> None:
    urls = {u.get("type"): u.text for u in _manifest().findall("url")}
    assert set(urls) == {"website", "repository", "bugtracker"}
    assert all(u and u.startswith("https://") for u in urls.values())


def test_the_wheel_declares_its_pip_dependencies_and_keeps_gpl_opt_in() -> None:
    install = {Requirement(r).name.lower() for r in ast.literal_eval(_setup_kwargs()["install_requires"])}
    extras = {k: {Requirement(r).name.lower() for r in v}
              for k, v in ast.literal_eval(_setup_kwargs()["extras_require"]).items()}
    assert set(extras) == {"sweep", "arc-length", "test"}
    assert {"numpy", "numba", "pyyaml", "mcap", "mcap-ros2-support", "matplotlib"} <= install
    assert {"dask", "pyarrow"} <= extras["sweep"] and {"pytest", "hypothesis"} <= extras["test"]
    assert extras["arc-length"] == GPL_DISTRIBUTIONS
    # the GPL dependency is in none of what the node's environment installs by default ...
    assert not GPL_DISTRIBUTIONS & (install | extras["sweep"] | _requirement_names("requirements.txt"))
    # ... and in the developers' one, so the tests cover the arc-length path
    assert GPL_DISTRIBUTIONS <= _requirement_names("requirements-dev.txt")
    # every pip dependency of the wheel is pinned in requirements.txt or required by a pinned one
    # (mcap brings zstandard and lz4): the versions tested together
    pinned = _closure(_requirement_names("requirements.txt"))
    assert install | extras["sweep"] <= pinned


def test_without_arcgen_an_arc_length_corridor_is_a_one_line_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "arcgen", None)  # import arcgen raises ImportError
    runs = [[(0.0, 0.0), (0.1, 0.01 * k), (0.2, 0.0)] for k in (1, 2)]
    with pytest.raises(CorridorError, match=r"arcgen-python \(GPL-3.0.*extra arc-length") as info:
        arc_length_corridor(runs)
    assert "\n" not in str(info.value)
