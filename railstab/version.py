"""The version of railstab (one place: the package, its files and pyproject read it here)."""

__version__ = "0.2.1"
