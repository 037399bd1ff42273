"""The surface pass's output arrays are used again only once nothing holds them, and an
array used again is what a new one would be: zero outside the box, the pass's values in
it."""

from __future__ import annotations

import numpy as np
import pytest

import skinrender
from skinrender.rendering.reuse import ReusedArrays, zero_stale


def box_mask(shape, box) -> np.ndarray:
    mask = np.zeros(shape, bool)
    if box is not None:
        x0, y0, x1, y1 = box
        mask[y0:y1, x0:x1] = True
    return mask


def random_box(rng, height: int, width: int):
    x0, x1 = sorted(rng.integers(0, width + 1, size=2))
    y0, y1 = sorted(rng.integers(0, height + 1, size=2))
    return int(x0), int(y0), int(x1), int(y1)


def test_zero_stale_zeroes_what_the_old_box_covers_outside_the_new_one():
    rng = np.random.default_rng(3)
    shape = (13, 17)
    for _ in range(2000):
        old = random_box(rng, *shape)
        new = None if rng.random() < 0.05 else random_box(rng, *shape)
        array = np.where(box_mask(shape, old), rng.uniform(1, 2, shape), 0.0)
        before = array.copy()
        zero_stale(array, old, new)
        kept = box_mask(shape, old) & box_mask(shape, new)
        np.testing.assert_array_equal(array, np.where(kept, before, 0.0), err_msg=f"{old} {new}")


HOLDERS = {"the array": lambda a: a, "a view": lambda a: a[2:3, 1:],
           "a memoryview": memoryview, "a frame's field": lambda a: {"flow": a}}


@pytest.mark.parametrize("holder", HOLDERS)
def test_an_array_is_handed_out_again_only_once_nothing_holds_it(holder):
    arrays = ReusedArrays({"flow": ((6, 8, 2), np.float32)})
    first = arrays.get("flow", (1, 1, 5, 4))
    first[1:4, 1:5] = 7.0
    address = first.ctypes.data
    held = HOLDERS[holder](first)
    del first
    other = arrays.get("flow", (0, 0, 8, 6))
    assert other.ctypes.data != address              # still held: a new array
    del other
    assert arrays.get("flow", (0, 0, 8, 6)).ctypes.data != address
    del held
    again = arrays.get("flow", (3, 2, 6, 5))
    assert again.ctypes.data == address              # nothing holds it: the same memory
    assert not again[~box_mask((6, 8), (3, 2, 6, 5))].any()    # zero outside the new box
    assert (again[2:4, 3:5] == 7.0).all()            # inside: left for the pass to fill


def test_frames_kept_and_frames_let_go_have_the_same_ground_truth():
    """A run whose frames are dropped as they come (the pass's arrays used again, the
    boxes moving under an orbit) gives every frame the same arrays as a run that keeps
    them all (every array new)."""
    model = skinrender.load("fish")
    options = dict(size=(120, 90), frames=9, camera="orbit", flow=True, normals=True,
                   flow_format="kitti")
    kept = list(skinrender.render(model, **options))
    names = ("flow_forward", "flow_backward", "normals", "covered")
    assert len({getattr(f, name).ctypes.data for f in kept for name in names}) == 4 * 9
    addresses, streamed = set(), []
    for frame in skinrender.render(model, **options):
        addresses.add(frame.flow_forward.ctypes.data)
        streamed.append({name: getattr(frame, name).copy() for name in names})
        del frame
    assert len(addresses) < 9                        # the memory was used again
    for k, (a, b) in enumerate(zip(kept, streamed)):
        for name in names:
            np.testing.assert_array_equal(getattr(a, name), b[name], err_msg=f"{k} {name}")
        assert a.covered.any() and not a.covered.all()
    for name in names:          # nobody changes what is used again for a later frame
        with pytest.raises(ValueError, match="read-only"):
            getattr(kept[0], name)[0, 0] = 1
        with pytest.raises(ValueError):                 # nor unlocks it to
            getattr(kept[0], name).flags.writeable = True


def test_the_surface_pass_begun_before_the_colour_pass_reads_what_it_reads_after_it():
    """Started between the upload and the draw (so that a CPU rasterizer draws it while
    the colour pass is set up) and read after, the pass gives what it gives drawn after
    the colour pass, and the colour pass the same image; so does the first frame, whose
    pass pyrender's buffers are not yet made for (it is drawn after the colour pass)."""
    from .groundtruth_tools import play_run

    run = play_run("fish", size=(160, 120), orbit=True)
    try:
        renderer, window, path = run.renderer, run.window, run.cameras[0]
        asks = dict(normals=True, triangles=True, covered=True)
        for k in range(4):
            posed = window.posed(k)
            neighbours = [(window.posed(j), window.camera(path, j)) for j in (k - 1, k + 1)]
            renderer.set_camera(window.camera(path, k))
            started = []
            image = renderer.render(posed, lambda: started.append(
                renderer.surface_start(posed, *neighbours, **asks)))
            early = renderer.surface_finish(started[0])
            assert np.array_equal(renderer.render(posed), image)
            late = renderer.surface(posed, *neighbours, **asks)
            assert early.keys() == late.keys() == {"forward", "backward", "normals",
                                                   "triangles", "covered"}
            assert early["covered"].any()
            for name in late:
                np.testing.assert_array_equal(early[name], late[name], err_msg=f"{k} {name}")
    finally:
        run.close()
