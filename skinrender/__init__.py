"""skinrender: offline rendering of skeletal animation.

Pipeline, one module per stage: :mod:`formats` (files) -> :mod:`model` (a validated model)
-> :mod:`rig` (forward kinematics) -> :mod:`animation` (the walk) -> :mod:`skinning`
-> :mod:`rendering` -> :mod:`output`, with :mod:`cli` on top.
"""

import os

# One BLAS thread: the software rasterizer (llvmpipe) needs every core, and OpenBLAS's
# threads keep spinning after each product, which halves the rendering speed on 2 cores.
# Only takes effect if numpy is not imported yet; a value the user set is kept.
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
del _name

__version__ = "0.1.0"
