"""Where the installed or source-tree config/ and bags/ directories are."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from occupant_ros.errors import ConfigError

PACKAGE_NAME = "occupant_ros"
CONFIG_DIR_ENV = "OCCUPANT_ROS_CONFIG_DIR"
BAGS_DIR_ENV = "OCCUPANT_ROS_BAGS_DIR"

# Repository root when running from a source checkout or an editable install.
SOURCE_ROOT = Path(__file__).resolve().parents[1]


def _ament_share_dir() -> Path | None:
    """The package's share directory from the ament index, or None if not indexed."""
    try:
        from ament_index_python.packages import get_package_share_directory
    except ImportError:
        # Interpreter without ROS Python packages (e.g. a colcon install run by a
        # plain python3): read the ament index layout directly.
        for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
            if prefix and (Path(prefix) / "share/ament_index/resource_index/packages" / PACKAGE_NAME).is_file():
                return Path(prefix) / "share" / PACKAGE_NAME
        return None
    try:
        return Path(get_package_share_directory(PACKAGE_NAME, print_warning=False))
    except (LookupError, OSError):  # not indexed, or AMENT_PREFIX_PATH unset
        return None


def _candidates(subdir: str) -> list[Path]:
    found: list[Path] = []
    share = _ament_share_dir()
    if share is not None:
        found.append(share / subdir)
    # A plain pip install puts data_files under the prefix even when AMENT_PREFIX_PATH is unset.
    found.append(Path(sys.prefix) / "share" / PACKAGE_NAME / subdir)
    found.append(SOURCE_ROOT / subdir)
    return found


def _resolve(env_var: str, subdir: str) -> Path:
    override = os.environ.get(env_var)
    if override:
        path = Path(override)
        # An explicit override that does not exist is a user error, not a cue to fall back.
        if not path.is_dir():
            raise ConfigError(f"{env_var}={override} is not a directory")
        return path
    candidates = _candidates(subdir)
    for path in candidates:
        if path.is_dir():
            return path
    looked = ", ".join(str(p) for p in candidates)
    raise ConfigError(f"no {subdir}/ directory found (looked in {looked}; set {env_var})")


def config_dir() -> Path:
    """Config directory: $OCCUPANT_ROS_CONFIG_DIR, else the installed share/occupant_ros/config, else source config/."""
    return _resolve(CONFIG_DIR_ENV, "config")


def shipped_config_dir() -> Path:
    """The config directory the package ships: config_dir() without $OCCUPANT_ROS_CONFIG_DIR."""
    return next((p for p in _candidates("config") if p.is_dir()), SOURCE_ROOT / "config")


def bags_dir() -> Path:
    """Bundled recordings: $OCCUPANT_ROS_BAGS_DIR, else the installed share/occupant_ros/bags, else source bags/."""
    return _resolve(BAGS_DIR_ENV, "bags")
