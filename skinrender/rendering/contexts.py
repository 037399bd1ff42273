"""The offscreen OpenGL contexts that renderers draw in: one new context per renderer (the
default), or, in a process that renders many jobs (a ``skinrender batch`` worker), one
context kept for the whole process and handed from renderer to renderer.

Making a context costs more than a small job's frames (EGL or OSMesa initialisation,
and every shader program compiled again), so a batch worker keeps it: :func:`keep`
turns that on for the process. A renderer then gets the kept context resized to its
size (:func:`offscreen`), and when it closes (:func:`release`) the GPU resources of its
scene, vertex buffers and textures, are freed, so that memory stays flat over any number
of jobs. The compiled shader programs stay: there are a few (one per combination of
shader features), each made once per process.
"""

from __future__ import annotations


# Methods of pyrender's Renderer that a skinrender Renderer replaces on its instance.
HOOKS = ("_read_main_framebuffer", "_configure_main_framebuffer", "_shadow_mapping_pass",
         "_get_light_cam_matrices")


class _Kept:
    on = False          # keep() was called: one context for the process
    offscreen = None    # the kept pyrender.OffscreenRenderer, once made
    lent = False        # a renderer holds it now


_kept = _Kept()


def keep(on: bool = True) -> None:
    """From now on, renderers of this process share one context (see the module doc);
    ``keep(False)``: each makes its own again, and the kept one is deleted."""
    _kept.on = on
    if not on and _kept.offscreen is not None and not _kept.lent:
        _kept.offscreen.delete()
        _kept.offscreen = None


def offscreen(width: int, height: int):
    """A pyrender OffscreenRenderer of ``width`` x ``height`` for one renderer: a new one,
    or the process's kept one, resized (a second renderer at once gets a new one)."""
    from .backends import import_pyrender

    pyrender = import_pyrender()
    if not _kept.on or _kept.lent:
        return pyrender.OffscreenRenderer(width, height)
    if _kept.offscreen is None:
        _kept.offscreen = pyrender.OffscreenRenderer(width, height)
    else:
        _resize(_kept.offscreen, width, height)
    _kept.lent = True
    return _kept.offscreen


def release(renderer) -> None:
    """A renderer is done with ``renderer`` (an OffscreenRenderer from :func:`offscreen`):
    delete it, or if it is the kept one free what its scene put on the GPU."""
    if renderer is not _kept.offscreen:
        renderer.delete()
        return
    _kept.lent = False
    if not _kept.on:
        _kept.offscreen = None
        renderer.delete()
        return
    try:
        _free_scene(renderer)
    except Exception:
        # A context left broken by a failed job is not lent again: the next job makes
        # its own.
        _kept.offscreen = None
        try:
            renderer.delete()
        except Exception:
            pass
        raise


def _resize(renderer, width: int, height: int) -> None:
    """Point the kept context at a new size. EGL draws into pyrender's framebuffer, which
    pyrender remakes when the viewport changes; OSMesa draws into a buffer of ours."""
    renderer.viewport_width, renderer.viewport_height = width, height
    platform = renderer._platform
    if (platform.viewport_width, platform.viewport_height) != (width, height):
        platform.viewport_width, platform.viewport_height = width, height
        if not platform.supports_framebuffers():
            from OpenGL import arrays

            platform._buffer = arrays.GLubyteArray.zeros((height, width, 4))
    platform.make_current()
    inner = renderer._renderer
    inner.viewport_width, inner.viewport_height = width, height


def _free_scene(renderer) -> None:
    """Delete the vertex arrays, buffers and textures that the last scene's meshes put in
    the context (as pyrender's Renderer.delete does, less the programs and framebuffer)."""
    renderer._platform.make_current()
    inner = renderer._renderer
    for mesh in inner._meshes:
        for primitive in mesh.primitives:
            primitive.delete()
    for texture in inner._mesh_textures | inner._shadow_textures:
        texture.delete()
    inner._meshes, inner._mesh_textures, inner._shadow_textures = set(), set(), set()
    # The closed renderer's own hooks (its colour readback, single-sampled storage under
    # supersampling, the key light's shadow pass) go with it, and so does the framebuffer
    # they may have shaped: the next renderer configures its own.
    for hook in HOOKS:
        inner.__dict__.pop(hook, None)
    if inner._main_fb is not None:
        inner._delete_main_framebuffer()
