"""What skinrender changes of pyrender's own objects, so that a renderer is fast and its
bytes are the same in every process: a shader program cache keyed without the OpenGL
context (:class:`OneContextProgramCache`), and a scene that keeps its lights and meshes
in the order added (:func:`in_order_added`)."""

from __future__ import annotations

import os
from collections.abc import MutableSet

from .shadows import SHADOW_DEFINES, shadow_program


class OneContextProgramCache:
    """pyrender's shader program cache, keyed without the OpenGL context.

    pyrender keys each program by PyOpenGL's current-context object, which under OSMesa
    is a new ctypes pointer on every call, and ctypes pointers compare by identity: every
    frame missed the cache and compiled and kept one more program (3 MB of llvmpipe code
    a frame). A renderer owns a single context, so the shaders and defines are key enough.
    Programs that draw shadows are made here, with :func:`.shadows.shadow_program`'s
    cheaper lookups.
    """

    def __init__(self, cache, pyrender=None):
        self._cache = cache
        self._pyrender = pyrender
        self._programs = {}
        self._own = []

    def get_program(self, vertex_shader, fragment_shader, geometry_shader=None,
                    defines=None):
        key = (vertex_shader, fragment_shader, geometry_shader,
               tuple(sorted((defines or {}).items())))
        if key not in self._programs:
            if self._pyrender is not None and any(d in (defines or {}) for d in SHADOW_DEFINES):
                paths = [None if name is None else os.path.join(self._cache.shader_dir, name)
                         for name in (vertex_shader, fragment_shader, geometry_shader)]
                program = shadow_program(self._pyrender, *paths, defines)
                self._own.append(program)
            else:
                program = self._cache.get_program(vertex_shader, fragment_shader,
                                                  geometry_shader, defines)
            self._programs[key] = program
        return self._programs[key]

    def clear(self) -> None:
        for program in self._own:
            program.delete()
        self._cache.clear()
        self._programs, self._own = {}, []


class InsertionOrdered(MutableSet):
    """A set that iterates in the order its items were added (a dict's keys)."""

    def __init__(self, items=()):
        self._items = dict.fromkeys(items)

    def __contains__(self, item) -> bool:
        return item in self._items

    def __iter__(self):
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def add(self, item) -> None:
        self._items[item] = None

    def discard(self, item) -> None:
        self._items.pop(item, None)


# The scene's collections whose order pyrender's drawing follows.
ORDERED_COLLECTIONS = ("_point_light_nodes", "_spot_light_nodes", "_directional_light_nodes",
                       "_mesh_nodes")


def in_order_added(scene) -> None:
    """Make an empty pyrender Scene keep its lights and meshes in the order added.

    pyrender keeps them in sets, and its renderer binds the lights to the shader's light
    arrays (and draws their shadow maps) in the order it iterates ``scene.light_nodes``,
    the union of the per-kind sets, and draws meshes at the same distance from the camera
    (every part: they are placed in draw coordinates) in ``scene.mesh_nodes``' order. A
    set of nodes iterates by their ids, which differ from process to process, and light
    contributions summed in another order came out one level apart in some pixels. These
    collections keep the order the nodes were added in; ``Set.__or__`` makes the union one
    of them too (``_from_iterable`` is the class), and pyrender's add_node and
    remove_node use only add, remove, ``in`` and len, so its own code keeps the order.
    """
    for name in ORDERED_COLLECTIONS:
        current = getattr(scene, name)
        if not isinstance(current, InsertionOrdered):
            setattr(scene, name, InsertionOrdered(current))
