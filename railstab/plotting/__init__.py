"""Plots on top of railstab's results; they hold no physics.

Import from the topic modules:

- :mod:`railstab.plotting.modes`: eigenvalue maps, root loci, mode shapes
  along the train, plan-view animation of a mode;
- :mod:`railstab.plotting.contact`: wheel-rail contact (Hertz ellipse,
  creep coefficients);
- :mod:`railstab.plotting.studies`: critical speed against a parameter,
  sensitivity (tornado) charts;
- :mod:`railstab.plotting.diagrams`: what is modelled, drawn from a
  parameter set: the coned wheelset on the rails, a truck in plan and end
  view, the articulated trainset with the numbering of Table 1 (its three
  functions are also importable from here).
"""

from .diagrams import draw_trainset, draw_truck, draw_wheelset

__all__ = ["draw_wheelset", "draw_truck", "draw_trainset"]
