"""The version, from one place: the installed distribution's metadata (pyproject.toml)."""

from importlib import metadata

try:
    __version__ = metadata.version("coordspace")
except metadata.PackageNotFoundError:  # pragma: no cover (a source tree that is not installed)
    __version__ = "0+unknown"
