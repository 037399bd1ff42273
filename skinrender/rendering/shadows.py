"""The key light's shadow: pyrender's directional shadow mapping, with its light camera
fitted to each frame.

pyrender frames a directional light's shadow map on the scene's bounding box from when
the meshes were first seen (ours are rewritten in place every frame) and samples it with
REPEAT wrapping, so that receivers outside the map get shadows from its other side.
Here the map covers the model (the casters) tightly, its depth range also holds the floor
(the receiver: beyond the far plane pyrender drops the shadow), and it is sampled with
CLAMP_TO_BORDER, whose border (pyrender sets 1.0, the far plane) is unshadowed. The floor
is left out of the shadow pass: it shadows nothing, and left in, its own depth would
compare against itself and speckle.

pyrender filters each shadow lookup with 3 x 3 bilinear lookups (36 depth fetches a
fragment, for every fragment of the model and the floor), which on llvmpipe tripled the
floor's cost; one bilinear lookup (4 fetches) gives a crisp, unjagged edge at 1024 texels
over the model, for a fifth of the cost (README, Speed).
"""

from __future__ import annotations

import sys

import numpy as np

from .lights import facing_pose

# Texels across the model (pyrender's default is 2048): its shadow's edge is as sharp at
# 800x600 either way, and the pass (a clear and a draw of the model) costs a quarter.
MAP_SIZE = 1024
# pyrender's mesh.frag filters each shadow lookup so; shadow_program makes it one lookup.
PCF_LOOKUP = ("float shadow = PCF(shadow_map, textureSize(shadow_map, 0), "
              "light_coords.xy, compare);")
BILINEAR_LOOKUP = ("float shadow = texture2DShadowLerp(shadow_map, "
                   "textureSize(shadow_map, 0), light_coords.xy, compare);")
SHADOW_DEFINES = ("DIRECTIONAL_LIGHT_SHADOWS", "SPOT_LIGHT_SHADOWS")
MARGIN = 0.04            # share of the casters' extent added around them
GL_CLAMP_TO_BORDER = 0x812D
GL_NEAREST = 0x2600


def shadow_texture(pyrender):
    """A depth texture for a shadow map, clamped to its border (1.0: lit) outside."""
    sampler = pyrender.Sampler(magFilter=GL_NEAREST, minFilter=GL_NEAREST,
                               wrapS=GL_CLAMP_TO_BORDER, wrapT=GL_CLAMP_TO_BORDER)
    from OpenGL.GL import GL_FLOAT

    return pyrender.Texture(width=MAP_SIZE, height=MAP_SIZE, source_channels="D",
                            data_format=GL_FLOAT, sampler=sampler)


def orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    """(4, 4) OpenGL orthographic projection (glOrtho)."""
    return np.array([
        [2 / (right - left), 0, 0, -(right + left) / (right - left)],
        [0, 2 / (top - bottom), 0, -(top + bottom) / (top - bottom)],
        [0, 0, -2 / (far - near), -(far + near) / (far - near)],
        [0, 0, 0, 1.0]])


def light_camera(direction: np.ndarray, casters: np.ndarray,
                 receivers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The shadow camera's (4, 4) view V and projection P for a light shining from
    ``direction`` (3,) (towards the light): a square window around the (N, 3) casters
    with a margin, a depth range that holds them and the (M, 3) receivers."""
    pose = facing_pose(direction)
    view = np.linalg.inv(pose)
    cast = casters @ pose[:3, :3]                  # light axes: x, y across, z towards it
    every = np.vstack([cast, receivers @ pose[:3, :3]])
    low, high = cast[:, :2].min(axis=0), cast[:, :2].max(axis=0)
    centre = 0.5 * (low + high)
    half = 0.5 * float((high - low).max()) * (1 + 2 * MARGIN)
    half = max(half, 1e-6 * float(np.abs(every).max()) + 1e-30)
    depths = -every[:, 2]
    extent = float(depths.max() - depths.min())
    pad = MARGIN * extent + 1e-6 * float(np.abs(depths).max()) + 1e-30
    near, far = float(depths.min()) - pad, float(depths.max()) + pad
    projection = orthographic(centre[0] - half, centre[0] + half, centre[1] - half,
                              centre[1] + half, near, far)
    return view, projection


def bilinear_shadows(source: str) -> str:
    """mesh.frag's text with one bilinear shadow lookup for the 3 x 3 (unchanged where
    pyrender's text differs from the one this was written for)."""
    return source.replace(PCF_LOOKUP, BILINEAR_LOOKUP)


def shadow_program(pyrender, vertex_shader: str, fragment_shader: str,
                   geometry_shader: str | None, defines: dict):
    """A pyrender ShaderProgram for the given shader files (full paths) whose fragment
    shader's shadow lookups are bilinear_shadows'."""
    class BilinearShadowProgram(pyrender.shader_program.ShaderProgram):
        def _load(self, shader_filename):
            text = super()._load(shader_filename)
            return bilinear_shadows(text) if shader_filename == fragment_shader else text

    return BilinearShadowProgram(vertex_shader, fragment_shader, geometry_shader, defines)


class KeyShadow:
    """The key light's shadow in one pyrender renderer.

    Hooks pyrender's shadow pass (``install``): only the key light's node gets one, the
    ``hidden`` meshes (the floor) are left out of it, it draws into the map's own size,
    and with ``far_sides`` (every part a closed surface drawn with back faces culled) the
    map holds the model's far sides: pyrender culls back faces in this pass, and with
    clockwise as the front the faces towards the light are culled instead. A lit surface
    is then compared against the depth of the model's other side, not its own, and does
    not speckle where the texels slant across it (shadow acne); the far sides are unlit
    anyway. The light camera is the one ``fit`` made for the frame.
    """

    def __init__(self, pyrender, light, node, hidden=(), far_sides: bool = False):
        self.light, self.node = light, node
        self.hidden, self.far_sides = list(hidden), far_sides
        node.light.shadow_texture = shadow_texture(pyrender)
        self.matrices = (np.eye(4), np.eye(4))

    def install(self, inner) -> None:
        """Hook into pyrender's Renderer ``inner``."""
        self._module = sys.modules[type(inner).__module__]
        self._pyrender_pass = inner._shadow_mapping_pass
        inner._shadow_mapping_pass = self._shadow_pass
        inner._get_light_cam_matrices = self._light_camera

    def fit(self, direction: np.ndarray, casters: np.ndarray, receivers: np.ndarray) -> None:
        """Fit the light camera to this frame (see :func:`light_camera`)."""
        self.matrices = light_camera(direction, casters, receivers)

    def _light_camera(self, scene, light_node, flags):
        return self.matrices

    def _shadow_pass(self, scene, light_node, flags) -> None:
        from OpenGL import GL

        if light_node is not self.node:
            return
        shown = [mesh.is_visible for mesh in self.hidden]
        for mesh in self.hidden:
            mesh.is_visible = False
        if self.far_sides:
            GL.glFrontFace(GL.GL_CW)
        # pyrender sets the pass's viewport to its own default map size: ours instead.
        default_size = self._module.SHADOW_TEX_SZ
        self._module.SHADOW_TEX_SZ = light_node.light.shadow_texture.width
        try:
            self._pyrender_pass(scene, light_node, flags)
        finally:
            self._module.SHADOW_TEX_SZ = default_size
            GL.glFrontFace(GL.GL_CCW)
            for mesh, visible in zip(self.hidden, shown):
                mesh.is_visible = visible
