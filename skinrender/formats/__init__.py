"""Readers and writers for the model folder's files, each exactly to its spec.

- :mod:`.obj`: Wavefront OBJ meshes (``mesh.obj``)
- :mod:`.dmat`: libigl DMAT matrices, ASCII and binary (``weights.dmat``, ``pose.dmat``)
- :mod:`.bf`: the homework's bone forest (``skeleton.bf``)
- :mod:`.names`: one name per line (``joints.txt``)
- :mod:`.bvh`: Biovision Hierarchy motion capture (read; :mod:`.bvh_write` writes it)
"""

from .bf import read_bf, write_bf
from .bvh import read_bvh
from .bvh_write import write_bvh
from .dmat import read_dmat, write_dmat
from .names import read_names, write_names
from .obj import read_obj, write_obj

__all__ = ["read_bf", "write_bf", "read_bvh", "write_bvh", "read_dmat", "write_dmat", "read_names", "write_names",
           "read_obj", "write_obj"]
