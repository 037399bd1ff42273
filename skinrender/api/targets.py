"""Where a render goes, checked before anything is drawn: the output's kind from its name
(a GIF, a video, PNG frames in a folder or a ``%d`` pattern, one PNG image), its folder
and name, what the kind allows (a GIF's frame rate, a video's CRF and H.264's even
sizes), and the dataset files that need PNG frames.

Light on purpose (the CLI checks a command's output before numpy loads).
"""

from __future__ import annotations

import contextlib
import os
import re
from contextvars import ContextVar
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from .options import MAX_VIDEO_FPS, OptionError, RenderOptions, fps_text

MAX_GIF_FPS = 50          # GIF delays are whole centiseconds; browsers slow those under 2
FILE_SUFFIXES = (".gif", ".mp4", ".webm")   # one file for the whole animation
FRAME_NUMBER = re.compile(r"%(0\d+)?d")      # as output.sequence.FRAME_PATTERN
GIF, VIDEO, FRAMES, IMAGE = "gif", "video", "frames", "image"


@dataclass(frozen=True)
class Dataset:
    """What a PNG-frame output writes besides the frames: by_view: each view in its own
    folder (views: how many); depth, mask, flow, normals, parts: the files beside each
    frame; annotations, coco: the JSON files' paths, or None; depth_format, flow_format,
    normals_format: how the depth, the flow and the normals are written; instances: a
    scene's instance image beside each frame; amodal: how many characters' amodal
    silhouettes."""

    by_view: bool = False
    views: int | None = None
    depth: bool = False
    mask: bool = False
    annotations: Path | None = None
    flow: bool = False
    normals: bool = False
    parts: bool = False
    coco: Path | None = None
    instances: bool = False
    amodal: int = 0
    depth_format: str = "npy"
    flow_format: str = "npy"
    normals_format: str = "npy"

    @property
    def formats(self) -> dict:
        return {"depth_format": self.depth_format, "flow_format": self.flow_format,
                "normals_format": self.normals_format}

    @property
    def companions(self) -> list[str]:
        """The suffixes of the files beside each frame, in the order they are written."""
        from ..output.dataset import companion_suffixes

        return companion_suffixes(self)


@dataclass(frozen=True)
class Target:
    """A checked output: kind (GIF, VIDEO, FRAMES or IMAGE), path, fps, crf (a video's;
    None for the default), dataset (None: the frames alone) and stored (where OUT, its
    annotations or its COCO file is a URL, or OUT shards: :mod:`.stored`); shown: what
    messages call the output where it is written elsewhere first (a URL's staging
    folder), else None (its path)."""

    kind: str
    path: Path
    fps: Fraction = Fraction(30)
    crf: int | None = None
    dataset: Dataset | None = None
    stored: object = None      # a .stored.Stored: a URL or shards, not written in place
    shown: str | None = None


def frames_target(out: str | os.PathLike, options: RenderOptions, crf: int | None = None,
                  annotations: str | os.PathLike | None = None,
                  still: bool | None = None, coco: str | os.PathLike | None = None,
                  storage_options=(), shard_size: int | None = None,
                  characters: int = 0) -> Target:
    """The output ``out`` for a render with ``options``, checked (see the module
    docstring); ``annotations``, ``coco``: where the annotations JSON and the COCO file
    go (with ``options.annotations``, ``options.coco``); ``still``: whether one frame
    comes (default: whether the options ask for a still), which may go to a ``.png`` of
    its own; storage_options: (key, value) pairs for URL outputs; shard_size: samples
    per shard for a shard pattern (:mod:`.stored`); ``characters``: how many a scene has
    (its amodal files)."""
    from .stored import plain, stored_kind, with_store

    text = plain(os.fspath(out))
    annotations, coco = plain(annotations), plain(coco)
    path = Path(text)
    still = options.is_still if still is None else still
    stored = stored_kind(text, check_output_folder)
    if stored is not None:
        path, kind = stored
    elif path.suffix.lower() == ".png" and not FRAME_NUMBER.search(path.name) \
            and still and not is_folder(path):
        kind = IMAGE
        check_output_folder(text)
    else:
        path = animation_path(text)
        suffix = path.suffix.lower()
        kind = GIF if suffix == ".gif" else VIDEO if suffix in FILE_SUFFIXES else FRAMES
    check_settings(path, kind, options, crf)
    dataset = check_dataset(path, kind, options, annotations, coco, characters)
    if kind == FRAMES and dataset is not None and "%" in path.name and \
            path.suffix.lower() == ".png":
        from ..output.sequence import companion
        from .stored import check_pattern_name

        for suffix in dataset.companions:       # frame_%04d_flow_backward.png, ...
            check_pattern_name(text, companion(path.name, suffix))
    return with_store(Target(kind, path, options.fps, crf, dataset), text, storage_options,
                      shard_size, Dataset)


def animation_path(out: str) -> Path:
    """OUT for an animation: a ``.gif``, ``.mp4`` or ``.webm`` file, a folder (a new one
    when OUT ends with a slash and its parent exists), or a ``%d`` pattern ending
    ``.png``."""
    path = Path(out)
    if path.suffix.lower() in FILE_SUFFIXES:
        return check_output_folder(out)         # a folder named x.gif is refused now
    if is_folder(path):
        return path
    if out.endswith(("/", "\\")):
        return new_folder(out)
    check_output_folder(out)
    if path.suffix.lower() == ".png":
        name = path.name
        if len(FRAME_NUMBER.findall(name)) == 1 and "%" not in FRAME_NUMBER.sub("", name):
            from .stored import check_pattern_name

            check_pattern_name(out, name)
            return path
        raise OptionError("out", f"{out!r}: PNG frames need a folder or a pattern with one "
                          "frame number such as walk_%03d.png")
    raise OptionError("out", f"{out!r}: unknown output type (use a .gif, .mp4 or .webm "
                      "file, a folder, or a pattern such as walk_%03d.png)")


def new_folder(out: str) -> Path:
    """OUT, ending with a slash, as a folder to make: its parent exists, nothing is in its
    place, and its name is no frame pattern (which the PNG writers would take it for)."""
    path = Path(out)
    check_output_folder(out.rstrip("/\\"))
    if os.path.lexists(path):
        raise OptionError("out", f"{out!r} is not a folder")
    if FRAME_NUMBER.search(path.name):
        raise OptionError("out", f"{out!r}: a new folder's name has no frame number (for a "
                          "pattern, leave out the slash)")
    return path


# The folders (absolute, normalized) that ``skinrender batch`` makes before a job runs
# (skinrender/batch/folders.py). Its check of a manifest line runs the command's own
# checks within folders_made(), so that an output there may lack its folder; the
# commands and the API, run without it, refuse a missing folder.
_FOLDERS_MADE: ContextVar[frozenset] = ContextVar("skinrender_folders_made",
                                                  default=frozenset())


@contextlib.contextmanager
def folders_made(folders):
    """Within this block, outputs in ``folders`` (absolute, normalized) pass the checks
    below with those folders missing."""
    token = _FOLDERS_MADE.set(frozenset(folders))
    try:
        yield
    finally:
        _FOLDERS_MADE.reset(token)


def check_output_folder(out: str | os.PathLike, name: str = "out") -> Path:
    """OUT as a file to write: its folder exists (or a batch makes it) and it is not a
    folder itself; a URL where only walk's and play's outputs may be one is refused."""
    from ..output.stores import is_url

    if is_url(out):
        raise OptionError(name, f"{out!r}: a URL is for the outputs of walk and play and a "
                          "batch's reports (write this one to a local file)")
    path = Path(out)
    if not is_folder(path.parent, name) and \
            os.path.normpath(os.path.abspath(path.parent)) not in _FOLDERS_MADE.get():
        raise OptionError(name, f"folder {str(path.parent)!r} does not exist")
    if is_folder(path, name):
        raise OptionError(name, f"{os.fspath(out)!r} is a folder, not a file")
    return path


def is_folder(path: Path, name: str = "out") -> bool:
    """Path.is_dir, with a name the system refuses (over 255 bytes, say) an OptionError."""
    try:
        return path.is_dir()
    except OSError as e:
        raise OptionError(name, f"{str(path)!r}: {e.strerror or e}") from None


def looks_like_output(text: str) -> bool:
    """Whether ``text`` reads as an output name (a known suffix, a folder, a slash)."""
    return Path(text).suffix.lower() in (".png", ".obj", ".json", *FILE_SUFFIXES) \
        or is_folder(Path(text)) or text.endswith(("/", "\\"))


def check_settings(path: Path, kind: str, options: RenderOptions, crf: int | None) -> None:
    """What the output type allows: GIF's rates, a video's CRF scale and H.264's even
    sizes; a CRF only for a video."""
    if kind == GIF and options.fps > MAX_GIF_FPS:
        raise OptionError("fps", f"{fps_text(options.fps)} is too fast for a GIF (at most "
                          f"{MAX_GIF_FPS}: its delays are whole centiseconds; .mp4 and .webm "
                          f"take up to {MAX_VIDEO_FPS})")
    if kind != VIDEO:
        if crf is not None:
            raise OptionError("crf", "only a .mp4 or .webm OUT has a CRF")
        return
    from ..errors import SkinrenderError
    from ..output.video import VIDEO_FORMATS, check_video_size

    spec = VIDEO_FORMATS[path.suffix.lower()]
    if crf is not None and not 0 <= crf <= spec.max_crf:
        raise OptionError("crf", f"{crf} is past {spec.label}'s scale, 0 (best) to "
                          f"{spec.max_crf}")
    try:
        check_video_size(path, *options.size)
    except SkinrenderError as e:
        raise OptionError("size", str(e)) from None


def check_dataset(path: Path, kind: str, options: RenderOptions,
                  annotations: str | os.PathLike | None,
                  coco: str | os.PathLike | None = None,
                  characters: int = 0) -> Dataset | None:
    """The dataset outputs asked for, checked against the output (they need PNG frames),
    or None when none is."""
    for name, given, asked in (("annotations", annotations, options.annotations),
                               ("coco", coco, options.coco)):
        if given is not None and not asked:
            raise OptionError(name, f"a file for {name} needs a render with {name}=True")
    asked = [name for name, given in (("views", options.views is not None),
                                      ("depth", options.depth), ("mask", options.mask),
                                      ("annotations", options.annotations),
                                      ("flow", options.flow), ("normals", options.normals),
                                      ("parts", options.parts is not None),
                                      ("coco", options.coco),
                                      ("instances", options.instances),
                                      ("amodal", options.amodal)) if given]
    if not asked:
        return None
    if kind in (GIF, VIDEO, IMAGE):
        what = {GIF: "a GIF", VIDEO: "a video", IMAGE: "one image"}[kind]
        raise OptionError(tuple(asked), f"needs PNG frames (OUT a folder or a pattern such "
                          f"as frame_%04d.png), and {str(path)!r} is {what}")
    files = {}
    for name, given in (("annotations", annotations), ("coco", coco)):
        if given is not None:
            if Path(given).suffix.lower() != ".json":
                raise OptionError(name, f"{os.fspath(given)!r} is not a .json file name")
            from ..output.stores import is_url

            # a URL is checked by writing to its store (.stored), after these checks
            files[name] = given if is_url(given) else check_output_folder(given, name)
    if "annotations" in files and "coco" in files and \
            os.path.abspath(files["annotations"]) == os.path.abspath(files["coco"]):
        raise OptionError(("annotations", "coco"), "are two files: give them two names")
    return Dataset(by_view=options.views is not None, views=options.view_count,
                   depth=options.depth, mask=options.mask,
                   annotations=files.get("annotations"), flow=options.flow,
                   normals=options.normals, parts=options.parts is not None,
                   coco=files.get("coco"), depth_format=options.depth_format,
                   flow_format=options.flow_format, normals_format=options.normals_format,
                   instances=options.instances, amodal=characters if options.amodal else 0)


def writes_of(target: Target) -> tuple:
    """What ``target`` writes, as :mod:`..output.targets` entries (every file and frame
    pattern, for the checks that no output writes over an input or another output)."""
    from ..output.targets import file_writes, frame_writes

    if target.stored is not None:
        from .stored import stored_writes

        return stored_writes(target, writes_of)
    if target.kind != FRAMES:
        return file_writes(target.path)
    dataset = target.dataset or Dataset()
    return frame_writes(target.path, dataset.views, annotations=dataset.annotations,
                        companions=dataset.companions, coco=dataset.coco)


# output.targets names an entry's option as the command line shows it.
_OPTION_NAMES = {"OUT": "out", "'--annotations'": "annotations", "'--coco'": "coco",
                 "'--report'": "report"}


def refuse_inputs(writes, *sources) -> None:
    """An OptionError (the options name one file twice: as something read and as an
    output) where an output would write over a file that one of ``sources`` was read
    from: the same file (links followed), or one at the same place. A source is a Model
    (its ``inputs``), a PosedMesh (its ``inputs``), or (what, paths): files an option
    reads, such as ("the joint map", [path])."""
    from ..output.targets import Sequence, input_clash

    for source in sources:
        if source is None:
            continue
        if isinstance(source, tuple):
            what, inputs = source
        else:
            inputs = getattr(source, "inputs", ())
            what = f"the model {getattr(source, 'source', '')}".rstrip()
        found = input_clash(writes, inputs)
        if found is None:
            continue
        entry, path, read = found
        read_path = os.fspath(read)
        how = ""
        if isinstance(entry, Sequence):
            how = f" (named by {entry.pattern!r})"
        elif os.path.abspath(path) != os.path.abspath(read_path):
            how = f" (the same file as {read_path})"
        if what == "the model":        # a PosedMesh: the files it was posed from
            what = "the pose (one of the files it was read from)"
        raise OptionError(_OPTION_NAMES.get(entry.option, "out"),
                          f"{os.fspath(path)!r}{how} is an input of {what}; choose another "
                          "name")
