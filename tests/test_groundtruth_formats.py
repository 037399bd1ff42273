"""The ground truth in the formats the field's loaders read (--flow-format kitti|flo,
--depth-format png16|exr, --normals-format png16), read back by the readers people use:
OpenCV for the 16-bit PNGs, decoded as the KITTI devkit and RAFT's readFlowKITTI do;
.flo as RAFT's readFlow does; the OpenEXR module for the EXR depth. Each equals the
float32 .npy of the same frames within the format's precision, and exactly where it
says the value is defined."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import skinrender
from skinrender.cli import main
from skinrender.frame import Frame
from skinrender.output import png16

from .test_full_disk import tmpfs  # noqa: F401  (the fixture: a real 3 MB tmpfs)

cv2 = pytest.importorskip("cv2")
OpenEXR = pytest.importorskip("OpenEXR")

SIZE = (96, 72)


# --- The readers, as their projects publish them ------------------------------------

def read_flow_kitti(path) -> tuple[np.ndarray, np.ndarray]:
    """RAFT's readFlowKITTI (core/utils/frame_utils.py): OpenCV's 16-bit read, BGR to
    RGB, flow = (RG - 2^15) / 64, valid = B."""
    flow = cv2.imread(str(path), cv2.IMREAD_ANYDEPTH | cv2.IMREAD_COLOR)
    assert flow is not None and flow.dtype == np.uint16, path
    flow = flow[:, :, ::-1].astype(np.float32)
    flow, valid = flow[:, :, :2], flow[:, :, 2]
    return (flow - 2 ** 15) / 64.0, valid


def read_flo(path) -> np.ndarray:
    """RAFT's readFlow: the magic float 202021.25, width and height as int32, then
    (h, w, 2) float32."""
    with open(path, "rb") as f:
        magic = np.fromfile(f, np.float32, count=1)
        assert magic[0] == 202021.25, "Magic number incorrect. Invalid .flo file"
        w = int(np.fromfile(f, np.int32, count=1)[0])
        h = int(np.fromfile(f, np.int32, count=1)[0])
        data = np.fromfile(f, np.float32, count=2 * w * h)
        assert f.read() == b""
    return np.resize(data, (h, w, 2))


def read_png16(path) -> np.ndarray:
    """A 16-bit PNG through OpenCV, RGB order for a colour one."""
    image = cv2.imread(str(path), cv2.IMREAD_ANYDEPTH | cv2.IMREAD_ANYCOLOR)
    assert image is not None and image.dtype == np.uint16, path
    return image[:, :, ::-1] if image.ndim == 3 else image


def read_exr(path) -> tuple[dict, np.ndarray]:
    with OpenEXR.File(str(path), separate_channels=True) as f:
        channels = f.channels()
        assert list(channels) == ["Z"]
        header = f.header()
        return {"compression": header["compression"], "type": header["type"]}, \
            np.array(channels["Z"].pixels)


# --- One render, written in every format -------------------------------------------

@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The fish's frames (flow, depth, mask, normals), written as .npy (the reference)
    and in each other format; (frames, {format: folder})."""
    root = tmp_path_factory.mktemp("formats")
    frames = list(skinrender.render("fish", frames=3, size=SIZE, backend="osmesa", camera="orbit",
                                    flow=True, flow_format="kitti", depth=True, mask=True,
                                    normals=True))
    folders = {"npy": root / "npy", "kitti": root / "kitti", "flo": root / "flo"}
    skinrender.write(frames, folders["npy"], flow_format="npy")
    skinrender.write(frames, folders["kitti"], flow_format="kitti", depth_format="png16",
                     normals_format="png16")
    skinrender.write(frames, folders["flo"], flow_format="flo", depth_format="exr")
    return frames, folders


def npy(folder: Path, k: int, name: str) -> np.ndarray:
    return np.load(folder / f"frame_{k:04d}_{name}.npy")


def surface(folder: Path, k: int) -> np.ndarray:
    return np.load(folder / f"frame_{k:04d}_depth.npy") > 0


def test_each_format_has_todays_names_with_its_extension(written):
    _, folders = written
    names = {kind: sorted(p.name for p in folder.iterdir() if p.name.startswith("frame_0001"))
             for kind, folder in folders.items()}
    assert names["kitti"] == ["frame_0001.png", "frame_0001_depth.png",
                              "frame_0001_flow_backward.png", "frame_0001_flow_forward.png",
                              "frame_0001_mask.png", "frame_0001_normals.png"]
    assert names["flo"] == ["frame_0001.png", "frame_0001_depth.exr",
                            "frame_0001_flow_backward.flo", "frame_0001_flow_forward.flo",
                            "frame_0001_mask.png", "frame_0001_normals.npy"]


@pytest.mark.parametrize("way", ["forward", "backward"])
def test_kitti_flow_decodes_to_the_npy_flow_within_a_64th_and_exactly_where_defined(
        written, way):
    frames, folders = written
    for k in range(len(frames)):
        reference = npy(folders["npy"], k, f"flow_{way}")
        flow, valid = read_flow_kitti(folders["kitti"] / f"frame_{k:04d}_flow_{way}.png")
        here = surface(folders["npy"], k) & np.isfinite(reference).all(axis=-1)
        assert here.sum() > 100 and np.abs(reference[here]).max() > 0.5   # it moves
        assert np.array_equal(valid == 1, here) and set(np.unique(valid)) <= {0, 1}
        assert np.abs(flow[here] - reference[here]).max() <= 1 / 128   # rounded to 1/64
        assert np.all(flow[~here] == 0)                # undefined: R = G = 2^15


@pytest.mark.parametrize("way", ["forward", "backward"])
def test_flo_flow_reads_back_as_the_npy_flow_exactly_and_unknown_elsewhere(written, way):
    frames, folders = written
    for k in range(len(frames)):
        reference = npy(folders["npy"], k, f"flow_{way}")
        flow = read_flo(folders["flo"] / f"frame_{k:04d}_flow_{way}.flo")
        here = surface(folders["npy"], k) & np.isfinite(reference).all(axis=-1)
        assert flow.shape == SIZE[::-1] + (2,) and here.sum() > 100
        assert np.array_equal(flow[here].view(np.uint32), reference[here].view(np.uint32))
        assert np.all(np.abs(flow[~here]) >= 1e9)     # Middlebury's unknown


def test_png16_depth_is_millimetres_within_half_a_millimetre_and_0_off_the_surface(written):
    frames, folders = written
    for k in range(len(frames)):
        reference = npy(folders["npy"], k, "depth")
        mm = read_png16(folders["kitti"] / f"frame_{k:04d}_depth.png")
        assert mm.shape == SIZE[::-1]
        on = reference > 0
        assert np.array_equal(mm > 0, on) and on.sum() > 100
        error = np.abs(mm[on] / 1000.0 - reference[on].astype(np.float64))
        assert error.max() <= 0.0005 + 1e-9
        assert len(np.unique(mm[on])) > 10            # millimetres, not a few values


def test_exr_depth_is_the_float32_depth_bit_for_bit(written):
    frames, folders = written
    for k in range(len(frames)):
        reference = npy(folders["npy"], k, "depth")
        header, z = read_exr(folders["flo"] / f"frame_{k:04d}_depth.exr")
        assert z.dtype == np.float32 and z.shape == reference.shape
        assert np.array_equal(z.view(np.uint32), reference.view(np.uint32))
        assert header["compression"] == OpenEXR.ZIP_COMPRESSION


def test_png16_normals_are_half_n_plus_one_within_the_formats_step(written):
    frames, folders = written
    for k in range(len(frames)):
        reference = npy(folders["npy"], k, "normals")
        rgb = read_png16(folders["kitti"] / f"frame_{k:04d}_normals.png")
        assert rgb.shape == SIZE[::-1] + (3,)
        decoded = rgb / 65535.0 * 2 - 1
        assert np.abs(decoded - reference).max() <= 1 / 65535 + 1e-7
        assert np.all(rgb[~surface(folders["npy"], k)] == 32768)


def test_the_same_frames_give_the_same_bytes(written, tmp_path):
    frames, folders = written
    skinrender.write(frames, tmp_path / "again", flow_format="kitti", depth_format="png16",
                     normals_format="png16")
    for path in folders["kitti"].iterdir():
        assert (tmp_path / "again" / path.name).read_bytes() == path.read_bytes(), path.name
    skinrender.write(frames, tmp_path / "exr", flow_format="flo", depth_format="exr")
    for path in folders["flo"].iterdir():
        assert (tmp_path / "exr" / path.name).read_bytes() == path.read_bytes(), path.name


# --- What a format cannot hold -------------------------------------------------------

def synthetic_frame(k=0, **arrays) -> Frame:
    image = np.zeros((6, 8, 3), np.uint8)
    return Frame(index=k, view=0, time=0.0, t=None, image=image, camera=None, **arrays)


def test_kitti_clips_flow_past_its_range_marks_it_and_says_how_many(tmp_path, capsys):
    flow = np.zeros((6, 8, 2), np.float32)
    covered = np.zeros((6, 8), bool)
    covered[1:5, 2:7] = True
    flow[1, 2] = (511.98, -512.0)            # the ends of the range: kept
    flow[2, 3] = (600.0, 1.0)                # past them: clipped
    flow[3, 4] = (0.5, -700.25)
    flow[4, 5] = (np.nan, 0.0)               # no pixel in the neighbour frame
    flow[0, 0] = (3.0, 3.0)                  # no surface
    frame = synthetic_frame(flow_forward=flow, flow_backward=-flow, covered=covered)
    skinrender.write([frame], tmp_path / "out", flow_format="kitti")
    told = capsys.readouterr().err.strip().splitlines()
    decoded, valid = read_flow_kitti(tmp_path / "out" / "frame_0000_flow_forward.png")
    expected = covered.copy()
    expected[2, 3] = expected[3, 4] = expected[4, 5] = False
    assert np.array_equal(valid == 1, expected)
    assert np.abs(decoded[expected] - flow[expected]).max() <= 1 / 128
    assert tuple(decoded[2, 3]) == (32767 / 64, 1.0)          # clipped to the limit
    assert tuple(decoded[3, 4]) == (0.5, -512.0)
    assert tuple(decoded[1, 2]) == (511.984375, -512.0)
    assert np.all(decoded[4, 5] == 0) and np.all(decoded[0, 0] == 0)
    assert len(told) == 1, told
    # 2 forward, and 3 backward: -(511.98, -512) is past +511.98 in v
    assert told[0].startswith("skinrender: note: ") and "5 pixels of flow" in told[0] \
        and "clipped" in told[0] and "in 2 files" in told[0]


def test_png16_depth_clips_past_65_metres_and_keeps_a_near_surface_a_surface(tmp_path,
                                                                             capsys):
    depth = np.zeros((6, 8), np.float32)
    depth[1, 1:4] = (1.25, 65.5354, 65.5356)
    depth[2, 2] = 70.0
    depth[3, 3] = 0.0002                      # under half a millimetre
    skinrender.write([synthetic_frame(depth=depth)], tmp_path / "out", depth_format="png16")
    mm = read_png16(tmp_path / "out" / "frame_0000_depth.png")
    assert mm[1, 1] == 1250 and mm[1, 2] == 65535 and mm[1, 3] == 65535
    assert mm[2, 2] == 65535 and mm[3, 3] == 1
    assert np.count_nonzero(mm) == 5
    told = capsys.readouterr().err
    assert "2 pixels of depth past 65.535 m" in told
    assert "1 pixels of depth nearer than 0.5 mm" in told


def test_a_flow_format_needs_to_know_where_the_surface_is(tmp_path):
    flow = np.zeros((6, 8, 2), np.float32)
    frame = synthetic_frame(flow_forward=flow, flow_backward=flow)
    with pytest.raises(skinrender.SkinrenderError, match="flow_format"):
        skinrender.write([frame], tmp_path / "out", flow_format="flo")
    assert not (tmp_path / "out").exists()


# --- The PNG encoder -----------------------------------------------------------------

@pytest.mark.parametrize("shape", [(1, 1), (5, 7), (40, 33, 3), (2, 1, 3)])
def test_the_16_bit_png_encoder_round_trips_through_opencv_and_pillow(shape, tmp_path):
    from PIL import Image

    rng = np.random.default_rng(len(shape) * 100 + shape[0])
    image = rng.integers(0, 65536, shape, dtype=np.uint16)
    path = tmp_path / "a.png"
    png16.save_png16(path, image)
    assert np.array_equal(read_png16(path), image)
    with Image.open(path) as im:
        im.verify()                                  # every chunk's CRC
    if len(shape) == 2:
        assert np.array_equal(np.asarray(Image.open(path)), image)


def test_rows_outside_the_band_are_the_fill(tmp_path):
    rng = np.random.default_rng(5)
    band = rng.integers(0, 65536, (3, 600, 3), dtype=np.uint16)
    fill = (32768, 7, 0)
    png16.save_png16(tmp_path / "a.png", band, height=1100, top=517, fill=fill)
    image = read_png16(tmp_path / "a.png")
    assert image.shape == (1100, 600, 3)
    assert np.array_equal(image[517:520], band)
    rest = np.delete(image, range(517, 520), axis=0)
    assert np.all(rest == np.array(fill, np.uint16))
    png16.save_png16(tmp_path / "b.png", band[:0], height=9, top=0, fill=fill)   # no band
    assert np.array_equal(read_png16(tmp_path / "b.png"),
                          np.broadcast_to(np.array(fill, np.uint16), (9, 600, 3)))


# --- The options -------------------------------------------------------------------

def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], prog_name="skinrender")


def test_the_commands_write_each_format(tmp_path):
    result = run("walk", "--frames", "2", "--size", "48x36", "--backend", "osmesa",
                 "--flow", "--flow-format", "kitti", "--depth", "--depth-format", "exr",
                 "--normals", "--normals-format", "png16", "-q", f"{tmp_path}/out/")
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == [f"frame_{k:04d}{end}" for k in range(2)
                     for end in (".png", "_depth.exr", "_flow_backward.png",
                                 "_flow_forward.png", "_normals.png")]
    _, valid = read_flow_kitti(tmp_path / "out" / "frame_0000_flow_forward.png")
    _, z = read_exr(tmp_path / "out" / "frame_0000_depth.exr")
    assert np.array_equal(valid == 1, z > 0)        # the flow is defined on the surface


@pytest.mark.parametrize("args, named", [
    (["--flow-format", "kitti"], "'--flow-format' and '--flow'"),
    (["--depth-format", "png16"], "'--depth-format' and '--depth'"),
    (["--normals-format", "png16", "--flow"], "'--normals-format' and '--normals'"),
])
def test_a_format_without_its_output_is_a_usage_error(tmp_path, args, named):
    result = run("walk", "--frames", "2", "--size", "48x36", *args, tmp_path / "out")
    assert result.exit_code == 2 and named in result.stderr, result.output
    assert not (tmp_path / "out").exists()


def test_exr_without_openexr_says_what_to_install(tmp_path, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "OpenEXR" else real(name, *a))
    result = run("walk", "--frames", "2", "--depth", "--depth-format", "exr",
                 tmp_path / "out")
    assert result.exit_code == 2, result.output
    assert "pip install skinrender[exr]" in result.stderr and "--depth-format" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    with pytest.raises(skinrender.OptionError, match=r"skinrender\[exr\]"):
        skinrender.render("capsule", depth=True, depth_format="exr")


def test_a_batch_line_takes_the_formats(tmp_path):
    from .batch_helpers import batch

    line = {"command": "walk", "model": "capsule", "frames": 2, "size": "48x36",
            "flow": True, "flow-format": "flo", "depth": True, "depth-format": "png16",
            "out": "out/"}
    path = tmp_path / "m.jsonl"
    path.write_text(json.dumps(line) + "\n")
    result = batch(path, "--workers", "1", "-q")
    assert result.exit_code == 0, result.output
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == [f"frame_{k:04d}{end}" for k in range(2)
                     for end in (".png", "_depth.png", "_flow_backward.flo",
                                 "_flow_forward.flo")]
    with open(tmp_path / "out" / "frame_0000_flow_forward.flo", "rb") as f:
        assert f.read(4) == b"PIEH" and struct.unpack("<ii", f.read(8)) == (48, 36)


def test_the_datasets_pages_reading_snippets_read_the_files(tmp_path, monkeypatch):
    from .conftest import ROOT

    page = (ROOT / "docs" / "datasets.md").read_text()
    section = page.split("## File formats for the field's loaders")[1].split("\n## ")[0]
    snippets = section.split("```python\n")[1:]
    assert len(snippets) == 2
    first, second = (snippet.split("```")[0] for snippet in snippets)
    for folder, args in (("a", ["--flow-format", "kitti", "--depth-format", "png16",
                                "--normals", "--normals-format", "png16"]),
                         ("b", ["--flow-format", "flo", "--depth-format", "exr"])):
        (tmp_path / folder).mkdir()
        monkeypatch.chdir(tmp_path / folder)
        result = run("walk", "--frames", "2", "--size", "48x36", "--backend", "osmesa",
                     "--flow", "--depth", "-q", *args, "frames/")
        assert result.exit_code == 0, result.output
    monkeypatch.chdir(tmp_path / "a")
    names: dict = {}
    exec(first, names)
    assert np.array_equal(names["valid"] == 1, names["depth"] > 0) and names["valid"].any()
    assert np.abs(np.linalg.norm(names["normals"][names["depth"] > 0], axis=-1) - 1).max() < 1e-4
    monkeypatch.chdir(tmp_path / "b")
    exec(second, names)
    assert np.array_equal(names["known"], names["z"] > 0) and names["known"].any()


@pytest.mark.slow
def test_jobs_write_the_same_bytes_as_one_process(tmp_path):
    args = ["walk", "--frames", "4", "--size", "48x36", "--backend", "osmesa", "--flow",
            "--flow-format", "kitti", "--normals", "--normals-format", "png16", "-q"]
    for jobs in (1, 2):
        result = run(*args, "--jobs", jobs, f"{tmp_path}/j{jobs}/")
        assert result.exit_code == 0, result.output
    one = {p.name: p.read_bytes() for p in (tmp_path / "j1").iterdir()}
    two = {p.name: p.read_bytes() for p in (tmp_path / "j2").iterdir()}
    assert len(one) == 16 and one == two       # 4 frames: the PNG, two flows, the normals


def test_each_format_on_a_full_disk_says_one_line_and_leaves_nothing(tmpfs):
    """As tests/test_full_disk.py's sweep, for the formats' files: freed page by page,
    every run fails in one line naming its file, or writes everything."""
    import os

    from .test_full_disk import FILLER, PAGE, leave_free

    args = ["walk", "--model", "capsule", "--frames", "2", "--size", "32x24", "--backend",
            "osmesa", "-q", "--flow", "--flow-format", "kitti", "--depth", "--depth-format",
            "exr", "--normals", "--normals-format", "png16"]
    failed_at = set()
    for pages in range(0, 40):
        leave_free(tmpfs, pages * PAGE)
        result = run(*args, f"{tmpfs}/ds/")
        left = sorted(os.listdir(tmpfs))
        if result.exit_code == 0:
            assert left == ["ds", FILLER]
            assert len(os.listdir(tmpfs / "ds")) == 10
            break
        assert result.exit_code == 1, result.output
        line = result.stderr.strip()
        assert len(line.splitlines()) == 1 and line.startswith(f"skinrender: error: {tmpfs}/")
        assert line.endswith("No space left on device"), line
        assert left == [FILLER], left
        failed_at.add(os.path.basename(line.split(": ")[2]))
    else:
        pytest.fail("never written")
    assert {"frame_0000_flow_forward.png", "frame_0000_normals.png"} <= failed_at, failed_at


def test_an_exr_on_a_full_disk_is_an_oserror_with_its_reason(tmpfs):
    from skinrender.output.depthfiles import save_depth_exr

    from .test_full_disk import leave_free

    leave_free(tmpfs, 0)
    depth = np.random.default_rng(0).random((64, 64), dtype=np.float32)
    with pytest.raises(OSError) as caught:
        save_depth_exr(tmpfs / "d.exr", depth)
    assert "No space left on device" in caught.value.strerror, caught.value.strerror
    assert str(tmpfs) not in caught.value.strerror          # named by the writer, not here


def test_a_frame_whose_mask_is_0_and_255_marks_the_same_kitti_pixels(written, tmp_path):
    """A Frame made by hand (its mask read back from a PNG, 0 and 255) gives the KITTI flow
    the rendered frame gives: the mask is where the flow is defined from."""
    import dataclasses

    frames, folders = written
    k = 1
    mask = np.where(frames[k].covered, 255, 0).astype(np.uint8)
    by_hand = dataclasses.replace(frames[k], covered=None, mask=mask, depth=None,
                                  normals=None)
    skinrender.write([by_hand], tmp_path / "out", flow_format="kitti")
    for way in ("forward", "backward"):
        mine = (tmp_path / "out" / f"frame_0000_flow_{way}.png").read_bytes()
        assert mine == (folders["kitti"] / f"frame_{k:04d}_flow_{way}.png").read_bytes()
