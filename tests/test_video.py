"""MP4 and WebM, checked with an independent decoder: the ffmpeg binary that
imageio-ffmpeg ships (the writer uses PyAV's libav). Exactly the frames given, in order,
at exactly the rate asked for, in yuv420p, MP4 with its index first; memory flat in the
number of frames; an interruption or a failure leaves no file."""

from __future__ import annotations

import re
import resource
import signal
import struct
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main
from skinrender.api.options import parse_fps
from skinrender.errors import SkinrenderError
from skinrender.loading import load_model
from skinrender.output import VideoWriter
from skinrender.scene.frames import render_frames
from skinrender.looks import ALL_JOINTS, View
from skinrender.scene.single import walk_shot

from .conftest import ROOT
from .test_interrupt import start_walk, wait_until_writing

imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
FFMPEG = imageio_ffmpeg.get_ffmpeg_exe()
SIZE = (160, 120)
# At the default CRF grey shading comes back at 41.5-44 dB; coloured edges lose chroma
# to 4:2:0 (half resolution each way), a large share of pixels at 160x120: 34.5-35.5 dB.
# A frame against its neighbour gives 22-29 dB: a missing, repeated or shifted frame fails.
GREY_PSNR, COLOUR_PSNR = 40.0, 33.0


# --- the independent decoder --------------------------------------------------------------

def decode(path: Path, width: int, height: int) -> np.ndarray:
    """(N, H, W, 3) uint8: every frame ffmpeg decodes, as RGB (by the stream's tags)."""
    proc = subprocess.run([FFMPEG, "-v", "error", "-i", str(path), "-f", "rawvideo",
                           "-pix_fmt", "rgb24", "-"], capture_output=True, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()
    return np.frombuffer(proc.stdout, np.uint8).reshape(-1, height, width, 3)


def timestamps(path: Path) -> list[Fraction]:
    """Each packet's presentation time in seconds, sorted, in the stream's own time base."""
    proc = subprocess.run([FFMPEG, "-v", "error", "-i", str(path), "-c", "copy", "-f",
                           "framecrc", "-"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    base = Fraction(re.search(r"^#tb 0: (\d+/\d+)$", proc.stdout, re.M)[1])
    rows = [line.split(",") for line in proc.stdout.splitlines() if not line.startswith("#")]
    return sorted(int(row[2]) * base for row in rows)


def stream_line(path: Path) -> str:
    proc = subprocess.run([FFMPEG, "-hide_banner", "-i", str(path)], capture_output=True,
                          text=True, timeout=60)
    return re.search(r"Stream #0:0.*Video: .*", proc.stderr)[0]


def top_level_boxes(path: Path) -> list[str]:
    """The MP4's top-level box types in file order, read by hand."""
    data, boxes, pos = path.read_bytes(), [], 0
    while pos < len(data):
        size, kind = struct.unpack(">I4s", data[pos:pos + 8])
        if size == 1:
            size = struct.unpack(">Q", data[pos + 8:pos + 16])[0]
        boxes.append(kind.decode())
        pos += size or len(data)
    return boxes


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = np.mean((a.astype(np.float64) - b) ** 2)
    return float("inf") if mse == 0 else 10 * np.log10(255 ** 2 / mse)


def check_close(back: np.ndarray, frames: list[np.ndarray], bound: float) -> None:
    """Frame k decodes close to input k, and no other input is nearer (the walk repeats
    poses: those tie)."""
    assert len(back) == len(frames)
    for k, got in enumerate(back):
        scores = [psnr(got, want) for want in frames]
        assert scores[k] >= bound, f"frame {k}: {scores[k]:.1f} dB"
        assert scores[k] == max(scores), f"frame {k} looks like frame {np.argmax(scores)}"


@pytest.fixture(scope="module")
def capsule_frames():
    model = load_model("capsule")
    grey = [f.image for f in render_frames(walk_shot(model, 12, 1.0, View(SIZE, "osmesa")))]
    colour = [f.image for f in render_frames(walk_shot(model, 12, 1.0, View(
        SIZE, "osmesa", weights=ALL_JOINTS)))]
    return grey, colour


def write(path: Path, frames, fps=30, **options) -> Path:
    writer = VideoWriter(path, fps, **options)
    try:
        for frame in frames:
            writer.append(frame)
        writer.close()
    except BaseException:
        writer.abort()
        raise
    return path


# --- walk ---------------------------------------------------------------------------------

@pytest.mark.parametrize("suffix, codec", [(".mp4", "h264 (High)"), (".webm", "vp9")])
def test_walk_writes_a_video_ffmpeg_decodes_to_the_frames(tmp_path, capsule_frames, suffix,
                                                         codec):
    out = tmp_path / f"walk{suffix}"
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", "--frames", "12", "--size",
                                       "160x120", "--backend", "osmesa", "--fps", "29.97",
                                       str(out)])
    assert result.exit_code == 0, result.output
    assert [p.name for p in tmp_path.iterdir()] == [out.name]
    check_close(decode(out, *SIZE), capsule_frames[0], GREY_PSNR)
    line = stream_line(out)
    assert f"Video: {codec}" in line and "yuv420p(tv, bt709" in line and "160x120" in line
    check_timestamps(out, 12, Fraction(30000, 1001))
    if suffix == ".mp4":
        boxes = top_level_boxes(out)
        assert boxes.index("moov") < boxes.index("mdat"), boxes          # +faststart


def check_timestamps(path: Path, count: int, fps: Fraction) -> None:
    """MP4: frame k at exactly k/fps. WebM keeps milliseconds: the nearest one."""
    times = timestamps(path)
    assert len(times) == count
    if path.suffix == ".mp4":
        assert times == [k / fps for k in range(count)]
    else:
        assert all(abs(t - k / fps) <= Fraction(1, 2000) for k, t in enumerate(times)), times


@pytest.mark.parametrize("suffix", [".mp4", ".webm"])
def test_coloured_frames_come_back_close(tmp_path, capsule_frames, suffix):
    out = write(tmp_path / f"c{suffix}", capsule_frames[1])
    check_close(decode(out, *SIZE), capsule_frames[1], COLOUR_PSNR)


@pytest.mark.parametrize("fps", [Fraction(30), Fraction(24000, 1001), Fraction(7, 3),
                                 Fraction(1, 2), Fraction(240), 12.5])
@pytest.mark.parametrize("suffix", [".mp4", ".webm"])
def test_any_rate_is_kept(tmp_path, capsule_frames, suffix, fps):
    out = write(tmp_path / f"r{suffix}", capsule_frames[0][:5], fps=fps)
    check_timestamps(out, 5, Fraction(fps))


def test_fps_option_reads_rates_exactly():
    read = {text: parse_fps(text) for text in
            ["30", "29.97", "23.976", "23.98", "59.94", "119.88", "12.5", "0.3", "29.9",
             "29.971", "30000/1001", "7/3"]}
    assert read == {"30": 30, "29.97": Fraction(30000, 1001), "23.976": Fraction(24000, 1001),
                    "23.98": Fraction(24000, 1001), "59.94": Fraction(60000, 1001),
                    "119.88": Fraction(120000, 1001), "12.5": Fraction(25, 2),
                    "0.3": Fraction(3, 10), "29.9": Fraction(299, 10),
                    "29.971": Fraction(29971, 1000), "30000/1001": Fraction(30000, 1001),
                    "7/3": Fraction(7, 3)}


@pytest.mark.parametrize("args, option", [
    (["--fps", "60", "x.gif"], "'--fps'"),              # GIF delays: at most 50
    (["--fps", "241", "x.mp4"], "'--fps'"),
    (["--fps", "1/0", "x.mp4"], "'--fps'"),
    (["--fps", "nan", "x.webm"], "'--fps'"),
    (["--crf", "52", "x.mp4"], "'--crf'"),
    (["--crf", "64", "x.webm"], "'--crf'"),
    (["--crf", "20", "x.gif"], "'--crf'"),
    (["--size", "161x120", "x.mp4"], "'--size'"),       # H.264 in 4:2:0: even sizes
])
def test_bad_video_options_are_usage_errors(tmp_path, monkeypatch, args, option):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", *args])
    assert result.exit_code == 2, result.output
    assert option in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_fast_rates_and_odd_sizes_where_they_work(tmp_path):
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", "--frames", "3", "--fps",
                                       "120", "--size", "81x61", "--backend", "osmesa",
                                       str(tmp_path / "odd.webm")])
    assert result.exit_code == 0, result.output
    assert len(decode(tmp_path / "odd.webm", 81, 61)) == 3
    check_timestamps(tmp_path / "odd.webm", 3, Fraction(120))


def test_weights_then_a_video_out_means_all_joints(tmp_path):
    """`--weights out.mp4`: OUT, not a joint named out.mp4 (as for .gif and .png)."""
    result = CliRunner().invoke(main, ["walk", "--model", "capsule", "--frames", "2", "--size",
                                       "32x24", "--backend", "osmesa", "--weights",
                                       str(tmp_path / "w.mp4")])
    assert result.exit_code == 0, result.output
    assert len(decode(tmp_path / "w.mp4", 32, 24)) == 2


def test_crf_trades_size_for_quality(tmp_path, capsule_frames):
    fine = write(tmp_path / "fine.mp4", capsule_frames[1], crf=10)
    coarse = write(tmp_path / "coarse.mp4", capsule_frames[1], crf=40)
    assert fine.stat().st_size > 2 * coarse.stat().st_size
    quality = [min(psnr(a, b) for a, b in zip(decode(p, *SIZE), capsule_frames[1]))
               for p in (fine, coarse)]
    assert quality[0] > quality[1] + 5


# --- the writer ---------------------------------------------------------------------------

def test_an_odd_size_mp4_is_refused_and_leaves_nothing(tmp_path):
    with pytest.raises(SkinrenderError, match=r"x\.mp4: H\.264 in yuv420p needs an even "
                                              r"width and height, not 33x24"):
        write(tmp_path / "x.mp4", [np.zeros((24, 33, 3), np.uint8)])
    assert list(tmp_path.iterdir()) == []


def test_a_frame_of_another_size_is_refused(tmp_path):
    frames = [np.zeros((24, 32, 3), np.uint8), np.zeros((26, 32, 3), np.uint8)]
    with pytest.raises(SkinrenderError, match="frame 1 is 32x26, not 32x24"):
        write(tmp_path / "x.webm", frames)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("background", [True, False], ids=["thread", "inline"])
def test_abort_and_no_frames_leave_nothing(tmp_path, capsule_frames, background):
    writer = VideoWriter(tmp_path / "a.mp4", 30, background=background)
    for frame in capsule_frames[0]:
        writer.append(frame)
    writer.abort()
    with pytest.raises(SkinrenderError, match="no frames"):
        write(tmp_path / "b.webm", [])
    assert list(tmp_path.iterdir()) == []


def test_thread_and_inline_give_the_same_frames(tmp_path, capsule_frames):
    outputs = []
    for background in (True, False):
        path = tmp_path / f"{background}.mp4"
        writer = VideoWriter(path, 30, background=background)
        for frame in capsule_frames[0]:
            writer.append(frame)
        writer.close()
        outputs.append(decode(path, *SIZE))
    assert np.array_equal(*outputs)


MEMORY_SCRIPT = """
import resource, sys
import numpy as np
from skinrender.output import VideoWriter
count, out = int(sys.argv[1]), sys.argv[2]
y, x = np.mgrid[0:240, 0:320]
writer = VideoWriter(out, 30)
for k in range(count):
    frame = np.stack([(x + 3 * k) % 256, (y + k) % 256, (x + y) % 256], axis=-1)
    writer.append(frame.astype(np.uint8))
writer.close()
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


@pytest.mark.slow
@pytest.mark.parametrize("suffix", [".mp4", ".webm"])
def test_memory_stays_flat_in_the_number_of_frames(tmp_path, suffix):
    """300 more raw 320x240 frames would be 69 MB: the peak grows by much less. (The
    first frames fill the encoder's lookahead, hence 100 frames to compare with.)"""
    peaks = {}
    for count in (100, 400):
        out = tmp_path / f"m{count}{suffix}"
        proc = subprocess.run([sys.executable, "-c", MEMORY_SCRIPT, str(count), str(out)],
                              capture_output=True, text=True, cwd=ROOT, timeout=240)
        assert proc.returncode == 0, proc.stderr
        peaks[count] = int(proc.stdout.split()[-1]) / 1024        # MiB
        assert len(timestamps(out)) == count
    assert peaks[400] - peaks[100] < 10, peaks


@pytest.mark.parametrize("suffix", [".mp4", ".webm"])
def test_packets_reach_the_file_as_they_come(tmp_path, suffix):
    """Nothing is held back to the end: before close most of the file is on disk (all
    but the encoder's lookahead of some 40 frames and libav's 256 kB write buffer)."""
    rng = np.random.default_rng(5)
    writer = VideoWriter(tmp_path / f"s{suffix}", 30, background=False)
    for _ in range(300):
        writer.append(rng.integers(0, 256, (96, 128, 3), dtype=np.uint8))
    (staged,) = [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    on_disk = staged.stat().st_size
    writer.close()
    assert on_disk > 0.6 * (tmp_path / f"s{suffix}").stat().st_size


def test_the_cli_does_not_load_libav_for_help():
    code = ("import sys\nfrom skinrender.cli import main\n"
            "try:\n    main(['walk', '--help'], prog_name='skinrender')\nexcept SystemExit:\n"
            "    pass\nprint('av' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=60)
    assert proc.stdout.splitlines()[-1] == "False", proc.stdout + proc.stderr


# --- interrupted or failed: nothing left ---------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("name, signum", [("walk.mp4", signal.SIGINT),
                                          ("walk.webm", signal.SIGTERM)], ids=["mp4", "webm"])
def test_an_interrupted_video_leaves_nothing(tmp_path, name, signum):
    """(Both signals go the same way; test_interrupt tries each with a GIF.)"""
    # Lossless colour frames that differ (20 a cycle): libav's 256 kB write buffer reaches
    # the file after some 100 frames.
    proc = start_walk(tmp_path / name, "--model", "capsule", "--cycles", "5000", "--size",
                      "320x240", "--weights", "--crf", "0")
    wait_until_writing(proc, tmp_path)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 130, stderr
    assert stderr.strip() == "skinrender: interrupted, no output written"
    assert list(tmp_path.iterdir()) == []


def limit_file_size() -> None:
    """In the child: files stop growing at 20 kB (EFBIG), as on a full disk."""
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["walk.mp4", "walk.webm"])
def test_a_failed_write_is_one_line_and_leaves_nothing(tmp_path, name):
    proc = subprocess.run([sys.executable, "-m", "skinrender", "walk", "--model", "capsule",
                           "--frames", "120", "--size", "320x240", "--backend", "osmesa",
                           "--weights", "--crf", "0", "-q", str(tmp_path / name)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120,
                          preexec_fn=limit_file_size)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip().splitlines() == \
        [f"skinrender: error: {tmp_path / name}: cannot write: File too large"]
    assert list(tmp_path.iterdir()) == []
