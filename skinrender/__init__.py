"""skinrender: offline rendering of skeletal animation.

Pipeline, one module per stage: :mod:`formats` (files) -> :mod:`model` (a validated model)
-> :mod:`rig` (forward kinematics) -> :mod:`animation` (the walk) -> :mod:`skinning`
-> :mod:`rendering` -> :mod:`output`, with :mod:`cli` on top.
"""

__version__ = "0.1.0"
