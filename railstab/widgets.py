"""The stability explorer, under its first name: ``railstab.widgets`` is
:mod:`railstab.explorer` (``from railstab.widgets import StabilityExplorer``
keeps working)."""

from .explorer import SLIDERS, SliderSpec, StabilityExplorer

__all__ = ["StabilityExplorer", "SliderSpec", "SLIDERS"]
