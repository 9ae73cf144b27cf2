"""Exception classes shared by the occupant_ros adapters (CLI, node, I/O)."""


class OccupantError(Exception):
    """Base class of every error occupant_ros raises on purpose."""


class ConfigError(OccupantError):
    """A configuration file, parameter or override is missing or invalid."""


class InputError(OccupantError):
    """A manoeuvre input (sample, CSV row, message) is malformed or out of range."""


class RecordingError(OccupantError):
    """An MCAP recording cannot be read, written or does not follow the convention."""


class TuningError(OccupantError):
    """A tuning run cannot start or finish (bad options, nothing to fit against)."""
