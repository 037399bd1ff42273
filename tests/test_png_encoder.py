"""skinrender's own PNG encoder (the frames, masks, parts and instances): every image the
readers people use decode is the array given, bit for bit, and a bad array is refused
before a file is made."""

from __future__ import annotations

import io

import cv2
import numpy as np
import pytest
from PIL import Image

import skinrender
from skinrender.errors import SkinrenderError
from skinrender.output.png import png_bytes, save_png

SHAPES = [(1, 1), (1, 9), (7, 1), (33, 17), (5, 6, 2), (1, 5, 3), (31, 20, 3), (6, 4, 4),
          (600, 800, 3)]


@pytest.mark.parametrize("dtype", ["u1", "<u2", ">u2"])
@pytest.mark.parametrize("shape", SHAPES, ids=[str(s) for s in SHAPES])
def test_what_opencv_and_pillow_decode_is_the_array(shape, dtype):
    rng = np.random.default_rng([*shape, *map(ord, dtype)])
    dtype = np.dtype(dtype)
    image = rng.integers(0, 2 ** (8 * dtype.itemsize), size=shape).astype(dtype)
    if len(shape) == 3 and shape[0] > 1:
        image = np.asfortranarray(image)             # not C-contiguous, too
    data = png_bytes(image)
    decoded = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if image.ndim == 3 and shape[2] >= 3:            # OpenCV's channels are BGR(A)
        decoded = decoded[..., [2, 1, 0, 3][:shape[2]]]
    if image.ndim == 3 and shape[2] == 2:            # OpenCV drops a grey image's alpha
        decoded = None
    if decoded is not None:
        assert decoded.dtype == np.dtype(f"u{dtype.itemsize}")
        np.testing.assert_array_equal(decoded, image)
    if dtype.itemsize == 1 or image.ndim == 2:       # Pillow reads no 16-bit colour
        np.testing.assert_array_equal(np.asarray(Image.open(io.BytesIO(data))), image)


@pytest.mark.parametrize("image", [np.zeros((4, 5), bool), np.zeros((4, 5), np.float32),
                                   np.zeros((4, 5, 5), np.uint8), np.zeros((0, 5), np.uint8),
                                   np.zeros((4, 5), np.int16), np.zeros(5, np.uint8)],
                         ids=["bool", "float", "5 channels", "empty", "int16", "1-D"])
def test_a_bad_array_is_refused_before_a_file_is_made(tmp_path, image):
    with pytest.raises(ValueError, match="a PNG image is"):
        save_png(tmp_path / "x.png", image)
    assert not list(tmp_path.iterdir())


def test_a_frame_whose_image_is_not_rgb_is_one_line_before_anything_is_written(tmp_path):
    frame = next(iter(skinrender.render("fish", size=(32, 24), frames=1)))
    import dataclasses

    rgba = dataclasses.replace(frame, image=np.zeros((24, 32, 4), np.uint8))
    with pytest.raises(SkinrenderError, match=r"item 0 is a Frame whose image is a uint8 "
                       r"array of shape \(24, 32, 4\), not an \(H, W, 3\) uint8 image"):
        skinrender.write([rgba], tmp_path / "out")
    assert not list(tmp_path.iterdir())
