"""Where a crowd stands: each character's start and heading drawn on the floor so that no
two footprints ever overlap over the whole shot, by rejection sampling as BEDLAM places
its crowds.

Conventions (the scene file's): the floor is the xz plane, y up; a heading is degrees
about y, 0 facing +z, positive turning +z towards +x (right-handed about +y, anticlockwise
seen from above), so a path along +z at heading 90 goes along +x. A character's
footprint is a disc of radius a quarter of its standing height (BEDLAM's 50 cm for an
adult), swept along its root's path; two characters i and j are apart at a frame when
their discs' centres are at least r_i + r_j apart, and a crowd is placed when every pair
is apart at every frame of the shot (the frames are the samples: between two frames the
discs are not checked).

    positions, headings = place_crowd(np.full(15, 0.5), paths, np.random.default_rng(7))
"""

from __future__ import annotations

import numpy as np

from skinrender.errors import SkinrenderError

MAX_TRIES = 2000          # candidates drawn for each character before giving up
CHECK_ELEMENTS = 1 << 21  # distances computed at once (candidates x placed x frames), ~16 MB
FIRST_TRIES = 4           # candidates drawn together at first (most find room at once),
TRIES_AT_ONCE = 256       # doubling up to this many while they do not
DENSITY = 0.25            # the default area: the starts' squares (side 2 r) cover a quarter


class CrowdError(SkinrenderError):
    """A crowd that cannot be placed: how many were, how many tries the next one had,
    and what to change."""


def place_crowd(radii: np.ndarray, paths: list[np.ndarray], rng: np.random.Generator,
                area: float | None = None,
                max_tries: int = MAX_TRIES) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) xz starts and (N,) headings (degrees, in [0, 360)) for N characters.

    radii: (N,) footprint radii (metres, > 0); paths: N arrays (F, 2), each character's
    root in xz relative to its start (its (0, 0)) at heading 0, sampled at the shot's F
    frames (the same F for all); rng: every draw comes from it, so the same generator
    state gives the same crowd; area: the side of the square, centred on the origin,
    that the starts are drawn in (metres; the paths may leave it), by default
    :func:`default_area`; max_tries: candidates for each character before CrowdError.

    Character by character, in order: a heading and a start drawn uniformly (heading in
    [0, 360), start in the square), the path turned by the heading and moved to the
    start, accepted when at every frame it is apart from every character accepted
    before; else drawn again, up to max_tries times. Candidates are tested in batches,
    each against all placed characters at all frames at once.
    """
    radii, paths = checked(radii, paths, area, max_tries)
    count = len(radii)
    frames = paths.shape[1] if count else 0
    side = default_area(radii, paths) if area is None else float(area)
    placed = np.empty((count, frames, 2))                  # (N, F, 2) world tracks
    starts, headings = np.empty((count, 2)), np.empty(count)
    for i in range(count):
        found = first_free(paths[i], radii[i], placed[:i], radii[:i], side, rng, max_tries)
        if found is None:
            raise CrowdError(
                f"cannot place the crowd: {i} of {count} characters placed, and character "
                f"{i} (footprint radius {radii[i]:g} m) found no free place in {max_tries} "
                f"tries in a {side:g} m square: ask for fewer characters or a larger area")
        starts[i], headings[i], placed[i] = found
    return starts, headings


def first_free(path: np.ndarray, radius: float, placed: np.ndarray, placed_radii: np.ndarray,
               side: float, rng: np.random.Generator, max_tries: int):
    """The first drawn (start (2,), heading, track (F, 2)) whose (F, 2) path keeps apart
    from the (M, F, 2) placed tracks, or None after max_tries candidates."""
    at_once = int(np.clip(CHECK_ELEMENTS // max(placed.shape[0] * len(path), 1),
                          1, TRIES_AT_ONCE))
    tried, batch = 0, min(FIRST_TRIES, at_once)
    while tried < max_tries:
        batch = min(batch, max_tries - tried)
        tried += batch
        headings = rng.uniform(0.0, 360.0, batch)                          # (B,)
        starts = rng.uniform(-side / 2, side / 2, (batch, 2))              # (B, 2)
        tracks = starts[:, None, :] + turned(path, headings)               # (B, F, 2)
        free = apart(tracks, radius, placed, placed_radii)                 # (B,)
        if free.any():
            k = int(free.argmax())
            return starts[k], headings[k], tracks[k]
        batch = min(2 * batch, at_once)
    return None


def turned(path: np.ndarray, headings: np.ndarray) -> np.ndarray:
    """(B, F, 2) an (F, 2) xz path turned by each of (B,) headings (degrees): a heading
    h takes +z to (sin h, cos h), so (x, z) becomes (x cos h + z sin h, z cos h - x sin h)."""
    h = np.radians(headings)[:, None]                                      # (B, 1)
    c, s = np.cos(h), np.sin(h)
    x, z = path[None, :, 0], path[None, :, 1]                              # (1, F)
    return np.stack([x * c + z * s, z * c - x * s], axis=-1)


def apart(tracks: np.ndarray, radius: float, placed: np.ndarray,
          placed_radii: np.ndarray) -> np.ndarray:
    """(B,) whether each of (B, F, 2) candidate tracks of footprint ``radius`` is at least
    radius + r_j from each of the (M, F, 2) placed tracks at every frame."""
    if not len(placed):
        return np.ones(len(tracks), dtype=bool)
    gap = tracks[:, None, :, :] - placed[None, :, :, :]                    # (B, M, F, 2)
    squared = np.einsum("bmfk,bmfk->bmf", gap, gap)                        # (B, M, F)
    needed = (radius + placed_radii)[None, :, None] ** 2                   # (1, M, 1)
    return (squared >= needed).all(axis=(1, 2))


def default_area(radii: np.ndarray, paths: np.ndarray) -> float:
    """The default square's side, metres: twice the side of a square as large as the
    starts' footprint squares (side 2 r each; so they fill DENSITY of the area), plus the
    farthest any path goes from its start (so there is room for the walks too)."""
    if not len(radii):
        return 1.0
    footprints = float(np.sum((2 * radii) ** 2))
    reach = float(np.sqrt(np.einsum("nfk,nfk->nf", paths, paths)).max())
    return float(np.sqrt(footprints / DENSITY) + reach)


def checked(radii, paths, area, max_tries) -> tuple[np.ndarray, np.ndarray]:
    """(N,) radii and (N, F, 2) paths as float64, or ValueError naming what is wrong."""
    radii = np.asarray(radii, dtype=np.float64)
    if radii.ndim != 1 or not (np.isfinite(radii) & (radii > 0)).all():
        raise ValueError("radii must be (N,) finite footprint radii > 0")
    if len(paths) != len(radii):
        raise ValueError(f"{len(radii)} radii but {len(paths)} paths")
    arrays = [np.asarray(p, dtype=np.float64) for p in paths]
    for i, p in enumerate(arrays):
        if p.ndim != 2 or p.shape[1] != 2 or not len(p) or not np.isfinite(p).all():
            raise ValueError(f"path {i} must be (F, 2) finite xz positions, not {p.shape}")
        if len(p) != len(arrays[0]):
            raise ValueError(f"path {i} has {len(p)} frames, path 0 {len(arrays[0])}: the "
                             "paths are sampled at the same frames")
    if area is not None and not (np.isfinite(area) and area > 0):
        raise ValueError(f"area must be a side in metres > 0, not {area!r}")
    if isinstance(max_tries, bool) or not isinstance(max_tries, (int, np.integer)) \
            or max_tries < 1:
        raise ValueError(f"max_tries must be a whole number >= 1, not {max_tries!r}")
    stacked = np.stack(arrays) if arrays else np.empty((0, 0, 2))
    return radii, stacked
