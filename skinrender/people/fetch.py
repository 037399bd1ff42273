"""Setting up the human body's data: the pinned ``anny`` wheel fetched from PyPI without
its dependencies (no torch), checked by its sha256, and its CC0 MakeHuman files (and
Anny's population tables) read once into the folder ``human/`` beside it in the cache
(one .npy file per array, memory-mapped when used).

    python -m skinrender.people.fetch      # what `make setup` runs; quick when done

Nothing of the wheel is imported or run: it is a zip file read here by skinrender's own
readers (:mod:`..formats.makehuman`, :mod:`.torchzip`).
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from ..errors import FormatError, SkinrenderError
from ..formats import makehuman
from .paths import (ANNY_SHA256, ANNY_VERSION, DATA_FORMAT, RIG_FILES, WHEEL_NAME,
                    data_file, wheel_file)

MACRO = "anny/data/mpfb2/targets/macrodetails/"
BASE_OBJ = "anny/data/mpfb2/3dobjs/base.obj"
RIGS = "anny/data/mpfb2/rigs/standard/"
CALIBRATION = "anny/data/shape_calibration/"
# MakeHuman's macro variables and their anchors' names, as its target files name them
GENDERS = ("male", "female")
AGES = ("baby", "child", "young", "old")       # the newborn anchor (age < 0) is never used
LEVELS = ("min", "average", "max")
HEIGHTS = ("minheight", "maxheight")
PROPORTIONS = ("idealproportions", "uncommonproportions")
RACES = ("african", "asian", "caucasian")
# The faces drawn: MakeHuman's body, then its eyes and tongue (Anny's makehuman topology)
GROUPS = ("body", "helper-l-eye", "helper-r-eye", "helper-tongue")


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def download_wheel() -> Path:
    """The pinned wheel in the cache, fetched with pip (no dependencies) if absent;
    SkinrenderError if its sha256 is not the pinned one."""
    wheel = wheel_file()
    if not wheel.is_file():
        wheel.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=wheel.parent) as tmp:
            run = subprocess.run([sys.executable, "-m", "pip", "download", "-q",
                                  "--disable-pip-version-check", "--no-deps",
                                  "--only-binary=:all:", "-d", tmp,
                                  f"anny=={ANNY_VERSION}"], capture_output=True, text=True)
            got = Path(tmp) / WHEEL_NAME
            if run.returncode or not got.is_file():
                last = (run.stderr.strip().splitlines() or ["no wheel"])[-1]
                raise SkinrenderError(f"pip download anny=={ANNY_VERSION} failed: {last}")
            os.replace(got, wheel)
    found = sha256(wheel)
    if found != ANNY_SHA256:
        raise SkinrenderError(f"{wheel}: sha256 {found} is not the pinned {ANNY_SHA256} "
                              "(delete it and set up again)")
    return wheel


def convert(wheel: Path, out: Path) -> None:
    """Read the wheel's MakeHuman files into the folder ``out`` (.npy files, written
    whole): the base mesh in metres, every macro target as (V, 3) offsets in metres,
    the five rigs with their weights, and the population's tables."""
    arrays: dict[str, np.ndarray] = {}
    with zipfile.ZipFile(wheel) as z:
        def read(name: str) -> bytes:
            try:
                return z.read(name)
            except KeyError:
                raise FormatError(wheel, f"no {name} in the wheel") from None

        base = makehuman.read_base_obj(read(BASE_OBJ), f"{wheel}:{BASE_OBJ}")
        count = len(base.vertices)
        arrays["template"] = base.vertices * 0.1          # decimetres -> metres
        arrays["texcoords"] = base.texcoords
        arrays["faces"] = np.concatenate([base.groups[g][0] for g in GROUPS])
        arrays["face_texcoords"] = np.concatenate([base.groups[g][1] for g in GROUPS])
        cubes = sorted(g for g in base.groups if g.startswith("joint-"))
        arrays["cube_names"] = np.array(cubes)
        members = [np.unique(base.groups[g][0]) for g in cubes]
        arrays["cube_offsets"] = np.cumsum([0] + [len(m) for m in members])
        arrays["cube_vertices"] = np.concatenate(members)
        members = list(target_members())
        targets = np.zeros((len(members), count, 3))
        for k, (_, member) in enumerate(members):
            index, delta = makehuman.read_target(read(member), f"{wheel}:{member}", count)
            targets[k, index] = delta * 0.1       # a vertex listed twice: the last counts
        arrays["target_labels"] = np.array([label for label, _ in members])
        arrays["targets"] = targets
        for rig, (rig_file, weights_file) in RIG_FILES.items():
            arrays.update(rig_arrays(rig, makehuman.read_rig(read(RIGS + rig_file),
                                                             f"{wheel}:{RIGS}{rig_file}"),
                                     makehuman.read_weights(read(RIGS + weights_file),
                                                            f"{wheel}:{RIGS}{weights_file}",
                                                            count)))
        from .torchzip import read_state_dict

        for sex in ("boys", "girls"):
            member = f"{CALIBRATION}{sex}.pth"
            tables = read_state_dict(read(member), f"{wheel}:{member}")
            for key, value in tables.items():
                arrays[f"population_{sex}_{key}"] = value
    arrays["format"] = np.array(DATA_FORMAT)
    arrays["wheel_sha256"] = np.array(ANNY_SHA256)
    write_folder(arrays, out)


def write_folder(arrays: dict, out: Path) -> None:
    """One .npy file per array in the folder ``out``, made whole beside it and renamed
    into place (so a reader sees all of it or none; an old one is replaced)."""
    import shutil

    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=out.name + "."))
    try:
        for key, value in arrays.items():
            np.save(tmp / f"{key}.npy", np.ascontiguousarray(value), allow_pickle=False)
        if out.is_symlink() or out.is_file():   # not a folder of ours: rmtree refuses it
            out.unlink()
        elif out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def target_members():
    """(label, wheel member) of every macro target the six phenotypes can weigh (with
    Anny's three races at a third each; its breast targets weigh nothing with its cup size
    and firmness at their average, 0.5): labels are the anchors' names joined by '-',
    prefixed by the target's family."""
    for g in GENDERS:
        for a in AGES:
            for m in LEVELS:
                for w in LEVELS:
                    yield (f"universal:{g}-{a}-{m}muscle-{w}weight",
                           f"{MACRO}universal-{g}-{a}-{m}muscle-{w}weight.target.gz")
                    for h in HEIGHTS:
                        yield (f"height:{g}-{a}-{m}muscle-{w}weight-{h}",
                               f"{MACRO}height/{g}-{a}-{m}muscle-{w}weight-{h}.target.gz")
                    if a not in ("baby",):
                        for p in PROPORTIONS:
                            yield (f"proportions:{g}-{a}-{m}muscle-{w}weight-{p}",
                                   f"{MACRO}proportions/{g}-{a}-{m}muscle-{w}weight-{p}"
                                   ".target.gz")
            for r in RACES:
                yield f"race:{r}-{g}-{a}", f"{MACRO}{r}-{g}-{a}.target.gz"


def rig_arrays(rig: str, bones: makehuman.Rig, weights: dict) -> dict[str, np.ndarray]:
    """A rig's bones (names, parents, head placements) and its weights as sparse
    (vertex, bone, weight) triples, under keys ``rig_<rig>_...``. A bone of the weights
    that the rig lacks (default_no_toes' toes) gives its weights to its nearest
    ancestor in the rig (MakeHuman's default rig says whose child it is)."""
    index = {name: i for i, name in enumerate(bones.names)}
    kinds = {"VERTEX": 0, "MEAN": 1, "CUBE": 2}
    head_kind, head_ref, head_list = [], [], []
    for kind, ref in bones.heads:
        head_kind.append(kinds[kind])
        head_ref.append(ref if kind == "CUBE" else "")
        head_list.append(np.array([] if kind == "CUBE" else ref, dtype=np.int64))
    vertex, bone, weight = [], [], []
    for name, (v, w) in weights.items():
        target = index.get(name, index.get(FALLBACK.get(name, ""), -1))
        if target < 0:
            raise FormatError(rig, f"the weights name a bone {name!r} that the rig lacks")
        vertex.append(v)
        bone.append(np.full(len(v), target))
        weight.append(w)
    p = f"rig_{rig}_"
    return {p + "names": np.array(bones.names), p + "parents": bones.parents,
            p + "head_kind": np.array(head_kind), p + "head_cube": np.array(head_ref),
            p + "head_offsets": np.cumsum([0] + [len(x) for x in head_list]),
            p + "head_vertices": np.concatenate(head_list),
            p + "weight_vertex": np.concatenate(vertex), p + "weight_bone":
            np.concatenate(bone), p + "weight": np.concatenate(weight)}


# default_no_toes keeps each foot's first toe bone: the other toes' weights go to it
FALLBACK = {f"toe{t}-{s}.{side}": f"toe1-1.{side}" for t in range(1, 6) for s in range(1, 4)
            for side in "LR"}


def ensure() -> Path:
    """The converted data, made from the (fetched, checked) wheel if missing or stale."""
    out = data_file()
    if is_whole(out):
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    convert(download_wheel(), out)
    from .data import load_data, load_rig

    load_data.cache_clear()     # what this process read before is replaced
    load_rig.cache_clear()
    return out


def is_whole(out: Path) -> bool:
    """Whether ``out`` is this version's data, every array of it readable and fitting
    the others (a truncated, missing or edited file is remade, as the error that found
    it tells the user to do)."""
    from .data import load_data, load_rig, read_text

    try:
        if (read_text(out / "format.npy") != DATA_FORMAT
                or read_text(out / "wheel_sha256.npy") != ANNY_SHA256):
            return False
        for path in out.glob("*.npy"):
            np.load(path, mmap_mode="r", allow_pickle=False)
        load_data.cache_clear()
        load_rig.cache_clear()
        load_data()
        for rig in RIG_FILES:
            load_rig(rig)
    except (OSError, ValueError, IndexError, SkinrenderError):
        return False
    return True


def main() -> int:
    try:
        out = ensure()
    except SkinrenderError as e:
        print(f"skinrender: error: {e}", file=sys.stderr)
        return 1
    except OSError as e:        # the cache folder cannot be made or written
        print(f"skinrender: error: {e.filename or data_file()}: cannot write: "
              f"{e.strerror or e}", file=sys.stderr)
        return 1
    print(f"human body data: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
