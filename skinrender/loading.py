"""Finding and loading models: a bundled model by name, a model folder, a glTF file, a
BVH motion (its skeleton drawn as bones), a SMPL-family body model (a file or a folder
of genders) or an AMASS motion (:mod:`.people`)."""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np

from .animation import WalkClip
from .errors import SkinrenderError
from .files import recording
from .formats.folder import FolderModel, read_folder
from .model import MeshPart, Model, Skeleton, Skin
from .rig import compose, forward_kinematics
from .srgb import linear_rgba

GLTF_SUFFIXES = (".glb", ".gltf")
BVH_SUFFIX = ".bvh"
PEOPLE_SUFFIXES = (".npz", ".pkl")      # SMPL-family body models and AMASS motions


def bundled_models_dir() -> Path:
    """The folder of bundled models: inside the installed package, else the checkout's."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "assets", here.parent / "assets"):
        if candidate.is_dir():
            return candidate
    raise SkinrenderError("the bundled models are missing (no skinrender/assets folder)")


def bundled_models() -> dict[str, Path]:
    """Bundled model name -> its folder (one with a mesh.obj) or its .glb file, named by
    the folder's name or the file's stem."""
    try:
        root = bundled_models_dir()
    except SkinrenderError:
        return {}
    found = {}
    for p in sorted(root.iterdir()):
        if (p / "mesh.obj").is_file() or (p.suffix == ".glb" and p.is_file()):
            found.setdefault(p.stem if p.is_file() else p.name, p)
    return dict(sorted(found.items()))


def bundled_model_names() -> list[str]:
    return list(bundled_models())


def resolve_model(name_or_path: str | os.PathLike, what: str = "model") -> Path:
    """A model folder, glTF or BVH file from a bundled model's name or a path; ``what``
    names the option's kind in the error for a name that is none of them ("motion").

    A bare bundled name (``ogre``, ``fish``) means the bundled model even when the current
    folder holds a folder or file of that name; write ``./ogre`` for that one.
    """
    from .people.spec import HUMAN, is_human

    if is_human(name_or_path):      # built in code, no file: named by its name
        return Path(HUMAN)
    text = os.fspath(name_or_path)
    path = Path(text)
    bundled = bundled_models()
    if os.sep not in text and "/" not in text and text in bundled:
        return bundled[text]
    try:
        if path.is_dir():
            return path
        if path.suffix.lower() in GLTF_SUFFIXES + (BVH_SUFFIX,) + PEOPLE_SUFFIXES \
                and path.exists():
            return path             # the reader says what is wrong with a non-file
        if path.exists():
            raise SkinrenderError(f"{text}: not a model (expected a model folder, or a .glb, "
                                  ".gltf, .bvh, .npz or .pkl file)")
    except OSError as e:                    # a name over 255 bytes, say
        raise SkinrenderError(f"{text}: no such model: {e.strerror or e}") from None
    names = ", ".join(bundled_model_names()) or "none"
    if what == "motion":
        raise SkinrenderError(f"{text}: no such motion file (a .bvh, a glTF with "
                              f"animation, an AMASS .npz), nor a model folder or bundled "
                              f"model (bundled: {names})")
    raise SkinrenderError(f"{text}: no such model folder or file, nor a bundled model "
                          f"(bundled: {names}; or human)")


def load_model(name_or_path: str | os.PathLike) -> Model:
    """Load and cross-check a model folder, a glTF or BVH file, or a bundled model by name;
    its ``inputs`` are the files the load read. ``human`` (or a
    :class:`.people.spec.HumanSpec`, which ``--body``, ``--rig`` and ``--seed`` make) is
    the human body, built from Anny's data (:mod:`.people`)."""
    from .people.spec import as_spec, is_human

    if is_human(name_or_path):
        from .people.human_model import build_human

        return build_human(as_spec(name_or_path))
    path = resolve_model(name_or_path)
    with recording() as reads:
        if path.suffix.lower() in PEOPLE_SUFFIXES or (path.is_dir() and _is_body_folder(path)):
            from .people import load_people_file

            model = load_people_file(path)
        elif path.is_dir():
            model = model_from_folder(read_folder(path), str(path))
        elif path.suffix.lower() == BVH_SUFFIX:
            from .formats.bvh_model import load_bvh

            model = load_bvh(path)
        else:
            from .gltf import load_gltf

            model = load_gltf(path)
    return dataclasses.replace(model, inputs=tuple(reads))


def model_files(name_or_path: str | os.PathLike) -> tuple[Path, ...]:
    """The files a model's load can read, told without loading it (for checks of many
    jobs before any runs): a folder's model files that are there; a glTF file and each
    file that its buffers and images name by a relative URI. Only the JSON of a glTF file
    is read, through the bounded reader; () when there is no such model, and only the
    file itself when its JSON cannot be read (loading it says why); none for the human
    body (its data is skinrender's own setup's, not a stranger's)."""
    from .people.spec import is_human

    if is_human(name_or_path):
        return ()
    try:
        path = resolve_model(name_or_path)
        if path.is_dir() and _is_body_folder(path):
            from .people.body import gender_files

            return tuple(gender_files(path).values())
        if path.is_dir():
            from .formats.folder import FOLDER_FILES

            return tuple(path / name for name in FOLDER_FILES
                         if os.path.lexists(path / name))
        if path.suffix.lower() in (BVH_SUFFIX,) + PEOPLE_SUFFIXES:
            return (path,)
    except (SkinrenderError, OSError):
        return ()
    return (path, *(path.parent / name for name in _relative_uris(path)))


def _is_body_folder(path: Path) -> bool:
    from .people import is_body_folder

    return is_body_folder(path)


GLB_MAGIC = b"glTF"
GLB_HEADER = 20     # the file header and the first chunk's


def _relative_uris(path: Path) -> list[str]:
    """The file names that the buffers' and images' relative URIs of a glTF file give."""
    import json
    import struct
    from urllib.parse import unquote, urlsplit

    from .files import MAX_FILE_BYTES, read_head

    try:
        text = read_head(path, GLB_HEADER)
        if text[:4] == GLB_MAGIC:    # a .glb: its first chunk, the JSON
            length = struct.unpack_from("<I", text, 12)[0]
            text = read_head(path, GLB_HEADER + length)[GLB_HEADER:]
        else:
            text = read_head(path, MAX_FILE_BYTES)
        document = json.loads(text)
    except (SkinrenderError, ValueError, struct.error, RecursionError):
        return []
    names = []
    for kind in ("buffers", "images"):
        entries = document.get(kind) if isinstance(document, dict) else None
        for entry in entries if isinstance(entries, list) else []:
            uri = entry.get("uri") if isinstance(entry, dict) else None
            if isinstance(uri, str) and uri and not urlsplit(uri).scheme:
                name = unquote(uri)
                if name and "\0" not in name:
                    names.append(name)
    return names


def model_from_folder(data: FolderModel, source: str = "") -> Model:
    """A folder's joints become nodes (rest TRS: the offset and pose 1's rotation), one
    skin over all of them with inverse bind matrices A(j)^-1, one part (its colours, if
    the folder has them, turned from sRGB into linear RGBA once here), and the walk clip
    between its key poses."""
    joints = len(data.parents)
    ones = np.ones((joints, 3))
    skeleton = Skeleton(names=data.joint_names, parents=data.parents,
                        translations=data.offsets, rotations=data.poses[0], scales=ones,
                        rest_local=compose(data.offsets, data.poses[0], ones))
    rest_world = forward_kinematics(data.parents, data.offsets, data.poses[0])
    skin = Skin(joints=np.arange(joints), inverse_bind=np.linalg.inv(rest_world), name="skin")
    influences = _dense_to_sparse(data.weights)
    colors = None
    if data.colors is not None:
        colors = linear_rgba(data.colors)
    part = MeshPart(vertices=data.vertices, faces=data.faces, smooth_normals=True, skin=0,
                    joints=influences[0], weights=influences[1], colors=colors, name="mesh",
                    source="mesh.obj")
    clips = (WalkClip(data.poses),) if len(data.poses) >= 2 else ()
    return Model(skeleton=skeleton, skins=(skin,), parts=(part,), clips=clips,
                 key_poses=data.poses, name=data.name, source=source, kind="folder")


def _dense_to_sparse(weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(V, J) weights -> (V, K) joints and weights, K the most influences any vertex has."""
    from .skinning import Influences

    sparse = Influences.from_dense(weights)
    return sparse.joints, sparse.weights
