"""The package skeleton: manifest, setup metadata, ament marker and data-directory lookup."""

from __future__ import annotations

import ast
import importlib.metadata
import os
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

import occupant_ros
from occupant_ros import paths
from occupant_ros.errors import ConfigError, InputError, OccupantError, RecordingError

REPO = Path(__file__).resolve().parents[1]

EXPECTED_EXEC_DEPENDS = {
    "rclpy",
    "sensor_msgs",
    "geometry_msgs",
    "std_msgs",
    "std_srvs",
    "diagnostic_msgs",
    "visualization_msgs",
    "rosgraph_msgs",
    "python3-numpy",
    "python3-scipy",
    "python3-yaml",
}
EXPECTED_SCRIPTS = {
    "occupant": "occupant_ros.cli:main",
    "occupant_node": "occupant_ros.node:main",
    "occupant_lifecycle_node": "occupant_ros.node:lifecycle_main",
}


def _manifest() -> ET.Element:
    return ET.parse(REPO / "package.xml").getroot()


def _setup_kwargs() -> dict[str, ast.expr]:
    """Keyword arguments of the setup() call in setup.py, without running it."""
    tree = ast.parse((REPO / "setup.py").read_text())
    calls = [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "setup"
    ]
    assert len(calls) == 1, "setup.py must call setup() exactly once"
    return {kw.arg: kw.value for kw in calls[0].keywords if kw.arg is not None}


def _console_scripts_from_setup() -> dict[str, str]:
    entry_points = ast.literal_eval(_setup_kwargs()["entry_points"])
    scripts: dict[str, str] = {}
    for line in entry_points["console_scripts"]:
        name, target = (part.strip() for part in line.split("=", 1))
        scripts[name] = target
    return scripts


def test_manifest_is_format_3_ament_python_apache() -> None:
    root = _manifest()
    assert root.tag == "package"
    assert root.get("format") == "3"
    assert root.findtext("name") == "occupant_ros"
    assert root.findtext("license") == "Apache-2.0"
    assert root.findtext("export/build_type") == "ament_python"


def test_manifest_lists_exec_and_test_depends() -> None:
    root = _manifest()
    exec_depends = {e.text for e in root.findall("exec_depend")}
    assert EXPECTED_EXEC_DEPENDS <= exec_depends, EXPECTED_EXEC_DEPENDS - exec_depends
    assert {"python3-pytest", "python3-hypothesis", "python3-sympy"} <= {e.text for e in root.findall("test_depend")}


def test_versions_agree() -> None:
    setup_version = ast.literal_eval(_setup_kwargs()["version"])
    assert _manifest().findtext("version") == setup_version == occupant_ros.__version__


def test_setup_declares_console_scripts() -> None:
    assert _console_scripts_from_setup() == EXPECTED_SCRIPTS


def test_installed_metadata_matches_setup() -> None:
    # Only meaningful where the package is pip-installed (the .venv made by `make`).
    try:
        dist = importlib.metadata.distribution("occupant_ros")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("occupant_ros is not pip-installed in this interpreter")
    installed = {ep.name: ep.value for ep in dist.entry_points if ep.group == "console_scripts"}
    assert installed == EXPECTED_SCRIPTS
    assert dist.version == occupant_ros.__version__


@pytest.mark.parametrize("name", sorted(EXPECTED_SCRIPTS))
def test_console_script_target_is_callable(name: str) -> None:
    import importlib

    module_name, func_name = EXPECTED_SCRIPTS[name].split(":")
    assert callable(getattr(importlib.import_module(module_name), func_name))


def test_ament_resource_marker_exists_and_is_installed() -> None:
    marker = REPO / "resource" / "occupant_ros"
    assert marker.is_file()
    data_files = ast.literal_eval(ast.unparse(_setup_kwargs()["data_files"].elts[0]))
    assert data_files == ("share/ament_index/resource_index/packages", ["resource/occupant_ros"])


def test_setup_excludes_tests_from_packages() -> None:
    assert "exclude" in ast.unparse(_setup_kwargs()["packages"])
    assert "'test'" in ast.unparse(_setup_kwargs()["packages"])


def test_setup_cfg_puts_scripts_where_ros2_run_looks() -> None:
    text = (REPO / "setup.cfg").read_text()
    assert "script_dir=$base/lib/occupant_ros" in text.replace(" ", "")
    assert "install_scripts=$base/lib/occupant_ros" in text.replace(" ", "")


def test_error_classes_share_the_base() -> None:
    for cls in (ConfigError, InputError, RecordingError):
        assert issubclass(cls, OccupantError)
        assert not issubclass(OccupantError, cls)
    assert issubclass(OccupantError, Exception)


# --- data-directory lookup -------------------------------------------------


@pytest.fixture
def no_overrides(monkeypatch: pytest.MonkeyPatch) -> pytest.MonkeyPatch:
    monkeypatch.delenv(paths.CONFIG_DIR_ENV, raising=False)
    monkeypatch.delenv(paths.BAGS_DIR_ENV, raising=False)
    return monkeypatch


def _fake_ament_prefix(root: Path, with_dirs: tuple[str, ...]) -> Path:
    """An install prefix indexing occupant_ros, with the given share subdirectories."""
    (root / "share/ament_index/resource_index/packages").mkdir(parents=True)
    (root / "share/ament_index/resource_index/packages/occupant_ros").touch()
    for subdir in with_dirs:
        (root / "share/occupant_ros" / subdir).mkdir(parents=True)
    return root


def test_config_dir_exists_in_source_tree(no_overrides: pytest.MonkeyPatch) -> None:
    assert (REPO / "config").is_dir()
    found = paths.config_dir()
    assert found.is_dir()
    assert found.name == "config"


def test_env_override_wins(no_overrides: pytest.MonkeyPatch, tmp_path: Path) -> None:
    prefix = _fake_ament_prefix(tmp_path / "prefix", ("config", "bags"))
    no_overrides.setenv("AMENT_PREFIX_PATH", str(prefix))
    (tmp_path / "mine").mkdir()
    no_overrides.setenv(paths.CONFIG_DIR_ENV, str(tmp_path / "mine"))
    no_overrides.setenv(paths.BAGS_DIR_ENV, str(tmp_path / "mine"))
    assert paths.config_dir() == tmp_path / "mine"
    assert paths.bags_dir() == tmp_path / "mine"


def test_env_override_to_missing_dir_is_a_config_error(
    no_overrides: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    no_overrides.setenv(paths.CONFIG_DIR_ENV, str(tmp_path / "absent"))
    with pytest.raises(ConfigError, match=paths.CONFIG_DIR_ENV):
        paths.config_dir()


def test_ament_share_beats_source(no_overrides: pytest.MonkeyPatch, tmp_path: Path) -> None:
    prefix = _fake_ament_prefix(tmp_path, ("config", "bags"))
    no_overrides.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert paths.config_dir() == prefix / "share/occupant_ros/config"
    assert paths.bags_dir() == prefix / "share/occupant_ros/bags"


def test_ament_share_without_subdir_falls_back_to_source(
    no_overrides: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    prefix = _fake_ament_prefix(tmp_path / "prefix", ())
    source = tmp_path / "source"
    (source / "config").mkdir(parents=True)
    (source / "bags").mkdir()
    no_overrides.setenv("AMENT_PREFIX_PATH", str(prefix))
    no_overrides.setattr(sys, "prefix", str(tmp_path / "no-such-prefix"))
    no_overrides.setattr(paths, "SOURCE_ROOT", source)
    assert paths.config_dir() == source / "config"
    assert paths.bags_dir() == source / "bags"


def test_unset_ament_path_uses_pip_prefix_share(
    no_overrides: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    no_overrides.delenv("AMENT_PREFIX_PATH", raising=False)
    (tmp_path / "share/occupant_ros/config").mkdir(parents=True)
    no_overrides.setattr(sys, "prefix", str(tmp_path))
    assert paths.config_dir() == tmp_path / "share/occupant_ros/config"


def test_ament_index_read_without_ament_index_python(
    no_overrides: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    # A colcon install run by an interpreter that lacks the ROS Python packages.
    prefix = _fake_ament_prefix(tmp_path, ("config",))
    no_overrides.setenv("AMENT_PREFIX_PATH", os.pathsep.join([str(tmp_path / "other"), str(prefix)]))
    no_overrides.setitem(sys.modules, "ament_index_python", None)
    no_overrides.setitem(sys.modules, "ament_index_python.packages", None)
    assert paths.config_dir() == prefix / "share/occupant_ros/config"


def test_nothing_found_is_a_config_error_naming_the_places(
    no_overrides: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    no_overrides.delenv("AMENT_PREFIX_PATH", raising=False)
    no_overrides.setattr(sys, "prefix", str(tmp_path / "no-such-prefix"))
    no_overrides.setattr(paths, "SOURCE_ROOT", tmp_path / "empty-source")
    with pytest.raises(ConfigError, match="no bags/ directory found") as excinfo:
        paths.bags_dir()
    assert str(tmp_path / "empty-source" / "bags") in str(excinfo.value)
    assert "\n" not in str(excinfo.value)


def test_conftest_kept_dds_on_loopback() -> None:
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert 0 <= int(os.environ["ROS_DOMAIN_ID"]) <= 101


@pytest.mark.parametrize(("given", "kept"), [("150", False), ("232", False), ("abc", False), ("42", True)])
def test_conftest_chooses_its_own_domain_beyond_101(given: str, kept: bool) -> None:
    import subprocess
    env = dict(os.environ, ROS_DOMAIN_ID=given)
    code = "import runpy, os; runpy.run_path('test/conftest.py'); print(os.environ['ROS_DOMAIN_ID'])"
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True,
                         check=True).stdout.strip()
    assert (out == given) == kept and 0 <= int(out) <= 101
