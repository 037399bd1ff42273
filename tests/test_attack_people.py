"""Round 5 of the promises under attack (issue 23, item 4): SMPL-family body files,
AMASS motions and foot locking as a hostile user would feed them, each defect found
reproduced as the report gives it (small synthetic bodies: scripts/synthetic_smpl.py
with a few hundred vertices)."""

from __future__ import annotations

import contextlib
import io
import pickle
import signal
import struct
import subprocess
import sys
import time
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main

from .conftest import CORPUS
from .smpl_helpers import synthetic

CMU = CORPUS / "bvh" / "cmu_01_01_mb.bvh"
needs_corpus = pytest.mark.skipif(not CMU.is_file(), reason="../shared/corpus is absent")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], prog_name="skinrender")


def one_line_error(result, *words, code=1):
    """The result is one line of error naming ``words``, exit ``code``, no traceback."""
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("skinrender: error: "), result.output
    for word in words:
        assert word in lines[0], lines[0]
    return lines[0]


@contextlib.contextmanager
def small_sizes():
    """scripts/synthetic_smpl.py's bodies with a few hundred vertices (quick tests)."""
    module = synthetic()
    saved = dict(module.VERTICES), dict(module.FACES)
    module.VERTICES.update(smpl=240, smplh=520, smplx=560)
    module.FACES.update(smpl=400, smplh=800, smplx=900)
    try:
        yield module
    finally:
        module.VERTICES.update(saved[0])
        module.FACES.update(saved[1])


def small_body(family: str = "smpl", seed: int | None = None) -> dict:
    with small_sizes() as module:
        return module.synthetic_body(family, seed)


def npy_bytes(array: np.ndarray) -> bytes:
    out = io.BytesIO()
    np.save(out, array)
    return out.getvalue()


def zipped(members: dict[str, bytes], compression=zipfile.ZIP_STORED) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=compression) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return out.getvalue()


def body_npz(**replaced: bytes) -> bytes:
    """A small SMPL body's .npz bytes, with some members' .npy bytes replaced."""
    members = {f"{k}.npy": npy_bytes(v) for k, v in small_body().items()}
    members.update({f"{k}.npy": v for k, v in replaced.items()})
    return zipped(members)


def patch_headers(data: bytes, local: tuple[int, bytes], central: tuple[int, bytes]) -> bytes:
    """Every zip member's local and central header with bytes written at an offset."""
    data = bytearray(data)
    for signature, (offset, value) in ((b"PK\x03\x04", local), (b"PK\x01\x02", central)):
        at = data.find(signature)
        while at >= 0:
            data[at + offset:at + offset + len(value)] = value
            at = data.find(signature, at + 4)
    return bytes(data)


# -- 1. .npz archives that zipfile cannot open ---------------------------------------------

@pytest.mark.parametrize("local, central, words", [
    ((6, b"\x01"), (8, b"\x01"), "encrypted"),                       # the encryption flag
    ((8, struct.pack("<H", 99)), (10, struct.pack("<H", 99)), "compression method"),
], ids=["encrypted", "unknown-compression"])
def test_an_npz_zipfile_cannot_open_is_one_line(tmp_path, local, central, words):
    """Was a traceback (RuntimeError, NotImplementedError from zipfile)."""
    path = tmp_path / "SMPL_NEUTRAL.npz"
    path.write_bytes(patch_headers(body_npz(), local, central))
    for command in (("info", "--model", path), ("info", "--model", "ogre", "--motion", path)):
        one_line_error(run(*command), "SMPL_NEUTRAL.npz", words)


def test_a_damaged_deflate_stream_is_one_line(tmp_path):
    data = bytearray(zipped({f"{k}.npy": npy_bytes(v) for k, v in small_body().items()},
                            zipfile.ZIP_DEFLATED))
    first = data.find(b"PK\x03\x04")
    name_length, extra_length = struct.unpack("<HH", data[first + 26:first + 30])
    start = first + 30 + name_length + extra_length
    data[start:start + 64] = b"\xff" * 64                 # the first member's stream
    path = tmp_path / "SMPL_NEUTRAL.npz"
    path.write_bytes(bytes(data))
    one_line_error(run("info", "--model", path), "SMPL_NEUTRAL.npz")


# -- 2. an archive that inflates to far more than its size --------------------------------

def lying_header(shape: tuple, tail: bytes) -> bytes:
    header = f"{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}".ljust(117)
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", 118) + header.encode() + b"\n" + tail


def test_an_array_header_that_claims_more_than_its_member_holds_is_refused(tmp_path):
    """A 1.5 MB file whose v_template claims 10^12 x 3 numbers: 'out of memory', as if
    the machine were short of memory, where the file is wrong."""
    path = tmp_path / "SMPL_NEUTRAL.npz"
    path.write_bytes(body_npz(v_template=lying_header((10 ** 12, 3), bytes(240 * 24))))
    line = one_line_error(run("info", "--model", path), "SMPL_NEUTRAL.npz", "v_template")
    assert "out of memory" not in line and "holds" in line


def test_a_zip_bomb_is_refused_before_it_is_inflated(tmp_path):
    """A member whose zip directory says it inflates to 3 GB is refused from the
    directory: a 3.5 MB archive of 2.4 GB of zeros took 5 GB of memory and 26 s."""
    data = body_npz()
    at = data.find(b"PK\x01\x02")       # the first member's central uncompressed size
    data = data[:at + 24] + struct.pack("<I", 3_000_000_000) + data[at + 28:]
    path = tmp_path / "SMPL_NEUTRAL.npz"
    path.write_bytes(data)
    tracemalloc.start()
    try:
        result = run("info", "--model", path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    one_line_error(result, "SMPL_NEUTRAL.npz", "inflates")
    assert peak < 200e6


# -- 3. pickles that name only allowed things, and still harm -----------------------------

def raw_pickle(*parts: bytes) -> bytes:
    return pickle.PROTO + b"\x02" + b"".join(parts) + pickle.STOP


def global_(module: str, name: str) -> bytes:
    return pickle.GLOBAL + module.encode() + b"\n" + name.encode() + b"\n"


def long8(n: int) -> bytes:
    return pickle.LONG1 + b"\x08" + n.to_bytes(8, "little")


BOMBS = {
    # bytearray(2**29): 512 MB of zeros from 40 bytes (any size: 2**34 takes 16 GB)
    "bytearray": raw_pickle(global_("__builtin__", "bytearray"), long8(2 ** 29),
                            pickle.TUPLE1, pickle.REDUCE),
    # numpy.ndarray((2 10**7, 3)): 480 MB (10**9: 24 GB), touched by the checks
    "ndarray": raw_pickle(pickle.EMPTY_DICT, pickle.SHORT_BINUNICODE, b"\x0av_template",
                          global_("numpy", "ndarray"), pickle.MARK, long8(2 * 10 ** 7),
                          pickle.BININT1, b"\x03", pickle.TUPLE, pickle.TUPLE1, pickle.REDUCE,
                          pickle.SETITEM),
    # copy_reg._reconstructor(bytearray, bytearray, 2**29): bytearray's __init__ again
    "reconstructor": raw_pickle(global_("copy_reg", "_reconstructor"),
                                global_("__builtin__", "bytearray"),
                                global_("__builtin__", "bytearray"), long8(2 ** 29),
                                pickle.TUPLE3, pickle.REDUCE),
    # numpy's _reconstruct(ndarray, (2 10**7, 3), b'b'), an array of 480 MB
    "reconstruct": raw_pickle(global_("numpy.core.multiarray", "_reconstruct"),
                              global_("numpy", "ndarray"), pickle.MARK, long8(2 * 10 ** 7),
                              pickle.BININT1, b"\x03", pickle.TUPLE, pickle.SHORT_BINBYTES,
                              b"\x01d", pickle.TUPLE3, pickle.REDUCE),
}


@pytest.mark.parametrize("name", sorted(BOMBS))
def test_a_pickle_cannot_make_skinrender_allocate_what_it_does_not_hold(tmp_path, name):
    path = tmp_path / "SMPL_NEUTRAL.pkl"
    path.write_bytes(BOMBS[name])
    tracemalloc.start()
    try:
        result = run("info", "--model", path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    line = one_line_error(result, "SMPL_NEUTRAL.pkl")
    assert "out of memory" not in line and "Unable to allocate" not in line
    assert peak < 100e6


def test_a_chumpy_array_that_wraps_itself_is_one_line(tmp_path):
    """A Ch whose 'x' is itself (the pickle's memo): a RecursionError traceback."""
    data = raw_pickle(global_("chumpy.ch", "Ch"), pickle.EMPTY_TUPLE, pickle.NEWOBJ,
                      pickle.BINPUT, b"\x01", pickle.EMPTY_DICT, pickle.SHORT_BINUNICODE,
                      b"\x01x", pickle.BINGET, b"\x01", pickle.SETITEM, pickle.BUILD,
                      pickle.BINPUT, b"\x02", pickle.EMPTY_DICT, pickle.SHORT_BINUNICODE,
                      b"\x0av_template", pickle.BINGET, b"\x02", pickle.SETITEM)
    path = tmp_path / "SMPL_NEUTRAL.pkl"
    path.write_bytes(data)
    one_line_error(run("info", "--model", path), "SMPL_NEUTRAL.pkl", "v_template")


def test_a_sparse_regressor_of_a_huge_shape_is_refused_before_it_is_made_dense(tmp_path):
    """A csr_matrix of shape 24 x 2,000,000 and no entries (a few hundred bytes) was
    made dense (384 MB, twice) before its shape was compared with the vertices."""
    module = synthetic()
    arrays = small_body()
    arrays["J_regressor"] = module._Named("scipy.sparse.csr", "csr_matrix", {
        "_shape": (24, 2_000_000), "format": "csr", "data": np.zeros(0),
        "indices": np.zeros(0, np.int32), "indptr": np.zeros(25, np.int32)})
    out = io.BytesIO()
    module.Python2Pickler(out, protocol=2).dump(arrays)
    path = tmp_path / "SMPL_NEUTRAL.pkl"
    path.write_bytes(out.getvalue())
    tracemalloc.start()
    try:
        result = run("info", "--model", path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    one_line_error(result, "SMPL_NEUTRAL.pkl", "J_regressor", "240")
    assert peak < 100e6


# -- 4. foot locking on takes of an odd length -------------------------------------------

def amass_file(path: Path, rate: float, frames: int = 4) -> Path:
    arrays = synthetic().synthetic_amass("smplh", frames=frames)
    arrays["mocap_framerate"] = np.array(rate)
    np.savez(path, **arrays)
    return path


def test_an_amass_frame_rate_of_a_frame_a_lifetime_is_one_line(tmp_path):
    """mocap_framerate 1e-300: 4 frames spread over 3e300 s; foot locking then failed
    with numpy's 'Maximum allowed size exceeded' (a traceback). The rate is bounded as a
    BVH's Frame Time is (at most 86400 s a frame)."""
    path = amass_file(tmp_path / "slow.npz", 1e-300)
    one_line_error(run("info", "--model", path), "slow.npz", "mocap_framerate", "86400")
    assert run("info", "--model", amass_file(tmp_path / "day.npz", 1 / 86400)).exit_code == 0


FOOT_PLAN = """
import sys, time, numpy as np
sys.path.insert(0, {root!r})
import skinrender
from skinrender.retarget import motion_clip
from tests.retarget_rigs import MIXAMO, humanoid
target = humanoid(MIXAMO, arms="A", name="mixamo.glb").model
clip, match = motion_clip(target, skinrender.load({motion!r}))
print(len(clip.feet.legs), clip.duration)
"""


def test_foot_locking_reads_a_sparse_take_at_its_keys_not_at_60_a_second(tmp_path):
    """4 AMASS frames a day apart: the feet were read 60 times a second over 3 days
    (15 million instants, hours). Now at most 8 instants between two keys."""
    from skinrender.retarget.footlock import DETECT_PER_KEY, detect_times

    keys = np.arange(4) * 86400.0
    assert len(detect_times(3 * 86400.0, keys)) <= DETECT_PER_KEY * 3 + 1
    np.testing.assert_array_equal(detect_times(1.0, np.arange(121) / 120.0),
                                  np.linspace(0.0, 1.0, 61))        # 60 a second as before
    motion = amass_file(tmp_path / "sparse.npz", 1 / 86400)
    code = FOOT_PLAN.format(root=str(Path(__file__).resolve().parent.parent),
                            motion=str(motion))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert float(done.stdout.split()[1]) == 3 * 86400.0


def long_daz_take(path: Path, frame_time: str, copies: int) -> Path:
    """The CMU take of the DAZ rig, its rows repeated ``copies`` times, at ``frame_time``."""
    head, motion = (CORPUS / "bvh" / "cmu_05_20_daz.bvh").read_text().split("MOTION", 1)
    rows = motion.strip().splitlines()[2:] * copies
    path.write_text(f"{head}MOTION\nFrames: {len(rows)}\nFrame Time: {frame_time}\n"
                    + "\n".join(rows) + "\n")
    return path


@needs_corpus
@pytest.mark.slow
def test_sigterm_stops_a_long_takes_foot_lock_plan(tmp_path):
    """A take of 19,728 keys a second apart (8 instants a key: 158,000), retargeted: a
    SIGTERM while its feet are read ended the command only 35 s later (the signal landed
    in numpy, only recorded, and the plan had no safe point). Exit 130, nothing left."""
    take = long_daz_take(tmp_path / "long.bvh", "1", 18)
    proc = subprocess.Popen([sys.executable, "-m", "skinrender", "play", "--model", str(CMU),
                             "--motion", str(take), "--frames", "3", "--size", "32x24",
                             "long.gif"], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(8)
    assert proc.poll() is None, proc.communicate()
    sent = time.monotonic()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert time.monotonic() - sent < 1.5, err
    assert proc.returncode == 130, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.bvh"]


# -- 5. outputs that are inputs -------------------------------------------------------------

@pytest.fixture(scope="module")
def genders(tmp_path_factory) -> Path:
    """A folder of a small SMPL-H female and male body, and a male AMASS motion."""
    folder = tmp_path_factory.mktemp("genders")
    (folder / "smplh").mkdir()
    with small_sizes() as module:
        for gender, seed in (("FEMALE", 2), ("MALE", 12)):
            np.savez(folder / "smplh" / f"SMPLH_{gender}.npz",
                     **module.synthetic_body("smplh", seed))
    arrays = synthetic().synthetic_amass("smplh")
    arrays["gender"] = np.array("male")
    np.savez(folder / "walk_male.npz", **arrays)
    return folder


@pytest.mark.parametrize("command, out", [
    (("pose", "--size", "32x24"), "still.png"),
    (("play", "--size", "32x24", "--frames", "2"), "clip.gif"),
    (("export",), "body.glb"),
])
def test_an_output_linked_to_the_body_a_motions_gender_picked_is_refused(
        genders, tmp_path, command, out):
    """The folder's neutral (here female) body is the model's input, and the male one
    that the male motion picks was read too, but only the first was checked: a link to
    SMPLH_MALE.npz was written over (the link replaced, exit 0)."""
    male = genders / "smplh" / "SMPLH_MALE.npz"
    before = male.read_bytes()
    link = tmp_path / out
    link.symlink_to(male)
    result = run(command[0], "--model", genders / "smplh", "--motion",
                 genders / "walk_male.npz", *command[1:], link)
    one_line_error(result, "SMPLH_MALE.npz", "is an input of", code=2)
    assert link.is_symlink() and male.read_bytes() == before


# -- 6. a folder of bodies whose files lead out of it -----------------------------------------

@pytest.mark.parametrize("layout", ["smplx", "amass"])
def test_a_body_folder_does_not_lead_out_of_itself(genders, tmp_path, layout):
    """A stranger's folder of bodies whose SMPLH_NEUTRAL.npz (or neutral/model.npz) is a
    link to a file elsewhere was read through it; a model folder refuses such links."""
    folder = tmp_path / "bodies"
    folder.mkdir()
    elsewhere = genders / "smplh" / "SMPLH_MALE.npz"
    if layout == "smplx":
        (folder / "SMPLH_NEUTRAL.npz").symlink_to(elsewhere)
    else:
        outside = tmp_path / "outside"
        outside.mkdir()
        (outside / "model.npz").write_bytes(elsewhere.read_bytes())
        (folder / "neutral").symlink_to(outside, target_is_directory=True)
    result = run("info", "--model", folder)
    one_line_error(result, "outside the model folder")
    # A link that stays inside the folder is read.
    inside = tmp_path / "inside"
    inside.mkdir()
    (inside / "SMPLH_MALE.npz").write_bytes(elsewhere.read_bytes())
    (inside / "SMPLH_FEMALE.npz").symlink_to("SMPLH_MALE.npz")
    assert run("info", "--model", inside).exit_code == 0


# -- 7. numbers beyond what can be drawn --------------------------------------------------

def small_npz(path: Path, **changes) -> Path:
    arrays = small_body()
    arrays.update({key: change(arrays[key]) for key, change in changes.items()})
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize("key, change, words", [
    ("v_template", lambda a: a * 1e300, "beyond the limit of 1e+12"),
    ("shapedirs", lambda a: a * 1e300, "beyond the limit of 1e+12"),
    ("posedirs", lambda a: a * 1e300, "beyond the limit of 1e+12"),
    ("J_regressor", lambda a: a * 1e300, "beyond the limit of 1e+12"),
    ("weights", lambda a: -a, "negative weight"),
    ("weights", lambda a: a * 3, "sum to 3"),
    ("weights", lambda a: a * 0, "sum to 0"),
    ("v_template", lambda a: a + 1j, "complex"),
    ("f", lambda a: a + 0.5, "not whole numbers"),
], ids=["v_template", "shapedirs", "posedirs", "J_regressor", "negative-weights",
        "weights-sum-3", "weights-sum-0", "complex", "fractional-faces"])
def test_a_body_whose_numbers_cannot_be_drawn_is_one_line_naming_the_key(
        tmp_path, key, change, words):
    """Was accepted (weights summing to 3 or 0, complex numbers, faces at 0.5) or a
    'numerical failure' naming no file (1e300)."""
    path = small_npz(tmp_path / "SMPL_NEUTRAL.npz", **{key: change})
    one_line_error(run("info", "--model", path), "SMPL_NEUTRAL.npz", key, words)


@pytest.mark.parametrize("betas", ["1e308", "1e308,1e308", "1e14"])
def test_betas_that_shape_the_body_beyond_the_limit_are_a_usage_error(tmp_path, betas):
    """--betas 1e308 was 'numerical failure ... the model's numbers', exit 1."""
    path = small_npz(tmp_path / "SMPL_NEUTRAL.npz")
    one_line_error(run("info", "--model", path, "--betas", betas), "'--betas'", "1e+12",
                   code=2)
    assert run("info", "--model", path, "--betas", "3,-3").exit_code == 0


def amass_with(path: Path, **arrays) -> Path:
    data = synthetic().synthetic_amass("smplh")
    data.update(arrays)
    np.savez(path, **data)
    return path


@pytest.mark.parametrize("key, value", [
    ("betas", np.full(16, 1e300)), ("trans", np.full((4, 3), 1e300)),
    ("poses", np.full((4, 156), 1e300)),
])
def test_an_amass_file_of_numbers_beyond_the_limit_is_one_line_naming_the_key(
        tmp_path, key, value):
    """Each was 'numerical failure' naming no file, exit 1, once played on a body."""
    motion = amass_with(tmp_path / "walk.npz", **{key: value})
    with small_sizes() as module:
        np.savez(tmp_path / "SMPLH_FEMALE.npz", **module.synthetic_body("smplh"))
    result = run("pose", "--model", tmp_path / "SMPLH_FEMALE.npz", "--motion", motion,
                 "--size", "32x24", tmp_path / "x.png")
    one_line_error(result, "walk.npz", key, "1e+12")
    assert not (tmp_path / "x.png").exists()


def test_a_gender_of_control_characters_is_one_line(tmp_path):
    """A gender of 'male\\x1b[31m...\\nsecond line' went to the terminal as it was (its
    escape sequence and a line of its own) in info's listing and the notes."""
    motion = amass_with(tmp_path / "walk.npz", gender=np.array("male\x1b[31mRED\nline"))
    line = one_line_error(run("info", "--model", motion), "walk.npz", "gender")
    assert "\x1b" not in line
    for gender in (b"male", "Female ", "robot"):      # bytes, spaces, an odd word: read
        assert run("info", "--model", amass_with(tmp_path / "g.npz",
                                                 gender=np.array(gender))).exit_code == 0


# -- 8. a folder of bodies of two families ----------------------------------------------------

def test_a_motions_gender_never_picks_a_body_of_another_family(genders, tmp_path):
    """A folder of SMPLX_NEUTRAL.npz and SMPLH_FEMALE.npz, a female motion: the SMPL-H
    body took the SMPL-X body's place, and --betas of 20 (fine for SMPL-X's 300 shape
    directions, not SMPL-H's 16) failed in numpy's einsum (a traceback)."""
    folder = tmp_path / "mixed"
    folder.mkdir()
    with small_sizes() as module:
        np.savez(folder / "SMPLX_NEUTRAL.npz", **module.synthetic_body("smplx"))
    (folder / "SMPLH_FEMALE.npz").write_bytes((genders / "smplh" / "SMPLH_FEMALE.npz")
                                              .read_bytes())
    motion = amass_with(tmp_path / "walk.npz", gender=np.array("female"))
    betas = ",".join(["0.1"] * 20)
    result = run("pose", "--model", folder, "--motion", motion, "--betas", betas,
                 "--size", "32x24", tmp_path / "x.png")
    assert result.exit_code == 0, result.output
    assert "SMPL-X" in result.output and "female" in result.output      # the note
    info = run("info", "--model", folder, "--motion", motion)
    assert info.exit_code == 0 and "SMPL-X neutral" in info.output


@pytest.mark.parametrize("command", [
    ("pose", "--size", "32x24", "x.png"), ("pose", "x.obj"), ("export", "x.glb"),
    ("play", "--size", "32x24", "--frames", "2", "--jobs", "2", "x.gif"), ("info",),
], ids=["pose-png", "pose-obj", "export", "play-jobs", "info"])
def test_the_note_of_a_folder_without_the_motions_gender_is_told_once(
        genders, tmp_path, command):
    """docs/formats/smpl.md: 'a motion's gender picks its own (with a note when the
    folder has none of that gender)'; the note was made, and never told."""
    motion = amass_with(tmp_path / "walk.npz", gender=np.array("neutral"))
    args = [str(tmp_path / a) if a.startswith("x.") else a for a in command]
    result = run(args[0], "--model", genders / "smplh", "--motion", motion, *args[1:])
    assert result.exit_code == 0, result.output
    assert result.output.count("no neutral body model in the folder; the female one "
                               "poses the motion") == 1, result.output


# -- 9. the API's betas -----------------------------------------------------------------------

@pytest.mark.parametrize("betas", [b"1,2", bytearray(b"1"), [1, "2"], [True, 1.0],
                                   [np.bool_(True)], ["1"]],
                         ids=["bytes", "bytearray", "a-str-in-a-list", "a-bool", "numpy-bool",
                              "strs"])
def test_betas_given_to_load_are_numbers(tmp_path, betas):
    """load(betas=b"1,2") shaped the body by the bytes' codes, 49, 44 and 50."""
    import skinrender
    from skinrender.api.errors import OptionError

    path = small_npz(tmp_path / "SMPL_NEUTRAL.npz")
    with pytest.raises(OptionError, match="betas"):
        skinrender.load(path, betas=betas)
    for good in ([1, 2.5], np.array([1.0, -2.0]), (np.float32(0.5), np.int64(1)), "1, 2"):
        assert len(skinrender.load(path, betas=good).body.betas) == 2


# -- 10. the same bytes: --jobs 2 and --jobs 1, and two fresh processes ---------------------

def cli(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "skinrender", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def same_bytes_three_ways(tmp_path, *args) -> None:
    """``play *args OUT`` with --jobs 1, --jobs 2, and --jobs 1 again in a fresh process:
    every file of OUT (PNG frames, depth, masks) the same bytes."""
    outs = []
    for k, jobs in enumerate((1, 2, 1)):
        out = tmp_path / f"run{k}"
        done = cli("play", *args, "--jobs", jobs, "--depth", "--mask", f"{out}/", cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        outs.append({p.name: p.read_bytes() for p in sorted(out.iterdir())})
    assert len(outs[0]) == 12 and outs[0] == outs[1] == outs[2]


@pytest.mark.slow
def test_a_body_with_its_amass_motion_gives_the_same_bytes_with_jobs(genders, tmp_path):
    same_bytes_three_ways(tmp_path, "--model", genders / "smplh", "--motion",
                          genders / "walk_male.npz", "--size", "48x36", "--frames", "4")


@needs_corpus
@pytest.mark.slow
def test_a_foot_locked_retarget_gives_the_same_bytes_with_jobs(tmp_path):
    take = CORPUS / "bvh" / "cmu_05_20_daz.bvh"
    info = cli("info", "--model", CMU, "--motion", take, cwd=tmp_path)
    assert "feet: locked where the source's are planted: left" in info.stdout
    same_bytes_three_ways(tmp_path, "--model", CMU, "--motion", take, "--size", "48x36",
                          "--frames", "4")


# -- 11. foot locking on degenerate takes (these held: kept as tests) -------------------------

def daz_take(path: Path, frame_time: float, rows) -> Path:
    head, motion = (CORPUS / "bvh" / "cmu_05_20_daz.bvh").read_text().split("MOTION", 1)
    path.write_text(f"{head}MOTION\nFrames: {len(rows)}\nFrame Time: {frame_time}\n"
                    + "\n".join(rows) + "\n")
    return path


def flying(rows):
    """The root 500 units further along x each frame: feet never still."""
    out = []
    for k, row in enumerate(rows):
        values = row.split()
        values[0] = str(float(values[0]) + 500 * k)
        out.append(" ".join(values))
    return out


@needs_corpus
@pytest.mark.parametrize("name, frame_time, make, feet", [
    ("still", 1 / 30, lambda rows: [rows[0]] * 30, "left 1 contact (0.967 s of 0.967 s)"),
    ("one-frame", 1 / 30, lambda rows: rows[:1], "left 1 contact (0 s of 0 s)"),
    ("frame-time-1e-6", 1e-6, lambda rows: rows[:60], "they never are"),
    ("never-touch", 1 / 30, lambda rows: flying(rows[:60]), "they never are"),
])
def test_foot_locking_on_a_degenerate_take(tmp_path, name, frame_time, make, feet):
    rows = (CORPUS / "bvh" / "cmu_05_20_daz.bvh").read_text().split("MOTION", 1)[1] \
        .strip().splitlines()[2:]
    take = daz_take(tmp_path / f"{name}.bvh", frame_time, make(rows))
    info = run("info", "--model", CMU, "--motion", take)
    assert info.exit_code == 0, info.output
    assert feet in info.output
    out = tmp_path / "out.gif"
    result = run("play", "--model", CMU, "--motion", take, "--size", "32x24", "--frames",
                 "3", out)
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 0


@pytest.mark.parametrize("target", ["model", "motion"])
def test_an_output_linked_to_the_body_file_or_the_amass_file_is_refused(
        genders, tmp_path, target):
    """These held (kept as tests): the model's .npz and the motion's .npz, through a link."""
    body, motion = genders / "smplh" / "SMPLH_FEMALE.npz", genders / "walk_male.npz"
    aimed = body if target == "model" else motion
    before = aimed.read_bytes()
    for out in ("x.png", "x.glb"):
        link = tmp_path / out
        link.symlink_to(aimed)
        command = ("pose", "--size", "32x24") if out.endswith(".png") else ("export",)
        result = run(command[0], "--model", body, "--motion", motion, *command[1:], link)
        one_line_error(result, aimed.name, "is an input of", code=2)
        assert link.is_symlink() and aimed.read_bytes() == before


def test_foot_locking_a_take_of_frame_time_1e_300(tmp_path):
    """A BVH may have any Frame Time above 0: at 1e-300 the feet's speeds overflowed
    ('numerical failure', exit 1) where --no-foot-lock played it. A still foot is still
    (speed 0), a moving one beyond any threshold."""
    from skinrender.retarget.contacts import speeds

    times = np.arange(5) * 1e-300
    still = np.zeros((5, 3))
    moving = np.stack([np.arange(5.0), np.zeros(5), np.zeros(5)], axis=1)
    with np.errstate(all="raise"):
        assert speeds(still, times).tolist() == [0.0] * 5
        assert (speeds(moving, times) > 1e299).all()          # 1 unit in 1e-300 s
        np.testing.assert_allclose(speeds(moving, np.arange(5) / 60.0), 60.0, rtol=1e-12)


@needs_corpus
def test_a_retarget_at_frame_time_1e_300_plays_foot_locked(tmp_path):
    rows = (CORPUS / "bvh" / "cmu_05_20_daz.bvh").read_text().split("MOTION", 1)[1] \
        .strip().splitlines()[2:62]
    take = daz_take(tmp_path / "fast.bvh", 1e-300, rows)
    result = run("play", "--model", CMU, "--motion", take, "--size", "32x24", "--frames",
                 "2", tmp_path / "out.gif")
    assert result.exit_code == 0, result.output


def test_an_npz_member_without_the_npy_suffix_is_read_as_np_load_reads_it(tmp_path):
    members = {(k if k == "v_template" else f"{k}.npy"): npy_bytes(v)
               for k, v in small_body().items()}
    path = tmp_path / "SMPL_NEUTRAL.npz"
    path.write_bytes(zipped(members))
    assert run("info", "--model", path).exit_code == 0


@pytest.mark.parametrize("kind", ["body", "motion"])
def test_long_doubles_beyond_float64_and_bools_are_one_line_naming_the_key(tmp_path, kind):
    """A float128 of 1e400 was a 'numerical failure (overflow encountered in cast)'
    naming no file; a bool frame rate (True) was read as 1 frame a second."""
    big = np.longdouble("1e400")
    if kind == "body":
        path = small_npz(tmp_path / "SMPL_NEUTRAL.npz",
                         v_template=lambda a: np.where(np.arange(len(a))[:, None] == 0, big,
                                                       a.astype(np.longdouble)))
        one_line_error(run("info", "--model", path), "SMPL_NEUTRAL.npz", "v_template",
                       "not finite")
        path = small_npz(tmp_path / "SMPL_NEUTRAL.npz", weights=lambda a: a > 0.5)
        one_line_error(run("info", "--model", path), "SMPL_NEUTRAL.npz", "weights", "bool")
    else:
        trans = synthetic().synthetic_amass("smplh")["trans"].astype(np.longdouble)
        trans[0, 0] = big
        path = amass_with(tmp_path / "walk.npz", trans=trans)
        one_line_error(run("info", "--model", path), "walk.npz", "trans", "not finite")
        path = amass_with(tmp_path / "walk.npz", mocap_framerate=np.array(True))
        one_line_error(run("info", "--model", path), "walk.npz", "mocap_framerate", "bool")


def test_a_body_without_faces_is_one_line(tmp_path):
    """f of shape 0 x 3: pose failed in the camera's framing (a traceback); an OBJ
    without faces is refused as it loads."""
    path = small_npz(tmp_path / "SMPL_NEUTRAL.npz", f=lambda a: a[:0])
    one_line_error(run("pose", "--model", path, "--size", "32x24", tmp_path / "x.png"),
                   "SMPL_NEUTRAL.npz", "f", "no faces")
    assert not (tmp_path / "x.png").exists()


def test_betas_on_a_body_the_motions_gender_picked_with_fewer_shape_directions(tmp_path):
    """SMPLX_NEUTRAL.npz of 300 shape directions and SMPLX_MALE.npz of 10, a male motion:
    --betas of 20 (fine for the neutral body) failed in numpy's einsum (a traceback); and
    without --betas the neutral body's 10 default betas went to a body of 5."""
    folder = tmp_path / "smplx"
    folder.mkdir()
    with small_sizes() as module:
        arrays = module.synthetic_body("smplx")
    np.savez(folder / "SMPLX_NEUTRAL.npz", **arrays)
    np.savez(folder / "SMPLX_MALE.npz", **{**arrays, "shapedirs": arrays["shapedirs"][..., :10]})
    motion = amass_with(tmp_path / "walk.npz", gender=np.array("male"))
    out = tmp_path / "x.png"
    result = run("pose", "--model", folder, "--motion", motion, "--betas",
                 ",".join(["0.1"] * 20), "--size", "32x24", out)
    one_line_error(result, "--betas", "20 coefficients", "SMPLX_MALE.npz", "10 shape")
    assert not out.exists()
    np.savez(folder / "SMPLX_MALE.npz", **{**arrays, "shapedirs": arrays["shapedirs"][..., :5]})
    bare = amass_with(tmp_path / "bare.npz", gender=np.array("male"), betas=np.zeros(0))
    result = run("pose", "--model", folder, "--motion", bare, "--size", "32x24", out)
    assert result.exit_code == 0, result.output
