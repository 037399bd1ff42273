"""glTF 2.0 in and out.

:func:`load_gltf` reads a .glb or .gltf into the project's Model: one small loader per
concept (nodes, skins, materials, meshes, animations; extensions as plug-ins) on top of
the low-level layer: containers, validation, binary data, images.

- :func:`load_document` -> :class:`Document`: a .glb or .gltf read and validated, with
  ``buffer(i)``, ``buffer_view(i)``, ``accessor(i)`` and ``image(i)`` decoded on demand;
- :data:`SUPPORTED_EXTENSIONS` / :func:`register_extension`: what the loader implements;
- :class:`GltfBuilder`: a deterministic writer of .glb and .gltf files.

Modules: container (GLB and JSON parsing), validate and check_* (the validation pass on
the JSON alone), fields (located typed reads), usage (accessor rules per role), layout
(component and element sizes), uris (data URIs and safe relative files), accessors,
images (decoded on first use), document, builder, limits (the 1e12 limit on places);
the extensions' plug-ins (plugins): draco (KHR_draco_mesh_compression, with DracoPy),
meshopt and meshopt_codec (EXT_ and KHR_meshopt_compression, decoded in numpy).
"""

from .builder import GltfBuilder
from .document import Document, load_document
from .extensions import SUPPORTED_EXTENSIONS, register_extension
from .fields import pointer
from .loader import load_gltf

__all__ = ["Document", "GltfBuilder", "SUPPORTED_EXTENSIONS", "load_document", "pointer",
           "register_extension", "load_gltf"]
