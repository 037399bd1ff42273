"""A batch manifest: JSON Lines, one render per line, checked whole before anything runs.

A line is an object with ``command`` (walk, play, pose, export, compare), ``out`` and the
command's options by their long names (``{"command": "play", "model": "fox.glb",
"clip": "Run", "fps": 24, "out": "fox/run.gif"}``). Each becomes the command's own
command line and goes through the command's own click definition: its parsing, types
and checks, and the checks its body makes of the options before it loads a model, so a
line is refused for what the CLI would refuse, in the CLI's words. Relative paths (``out``,
``annotations`` and ``model``, but a bundled model's bare name) resolve against the
manifest's folder, and so do the other options that name files (``motion``, ``map``,
``background``, ``parts``, ``coco``); an output's folder may be missing where the job
makes it (:mod:`.folders`).

No two lines may write the same file, and no line may write over a file that any line's
model is read from: each command says what it writes (every file and frame pattern, see
:mod:`..output.targets`), and files are compared where they land (links followed), not
by their names.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

from ..errors import FormatError
from ..formats._json import BadJson, parse_json
from ..output.targets import Outputs
from .folders import folders_to_make
from .jobs import COMMANDS, Job

# Options the CLI has that a batch job cannot take, and why.
REFUSED = {"jobs": "a batch renders its jobs in parallel itself (skinrender batch --workers N)",
           "help": "a job renders; for a command's options, run skinrender COMMAND --help"}
NO_MODEL_DEFAULT = "ogre"      # --model's default, for which worker has it loaded
# The options that name files, resolved against the manifest's folder: models (a bundled
# model's bare name as it is), files read, files written (their folders made as needed).
MODEL_PATHS = ("model", "motion")
READ_PATHS = ("map", "background", "parts")
WRITTEN_PATHS = ("annotations", "coco")


class _Checked(Exception):
    """The command got through its checks of the options to loading the model."""


def read_manifest(path: str | os.PathLike, storage_options=()) \
        -> tuple[list[Job], list[FormatError]]:
    """The jobs of the manifest at ``path``, and an error for each line that is not one;
    ``storage_options``: the batch's --storage-option pairs, given to every walk and play
    that writes a URL."""
    path = Path(path)
    folder = path.resolve().parent
    try:
        data = path.read_bytes()
    except OSError as e:
        raise FormatError(path, f"cannot read: {e.strerror or e}") from None
    jobs, errors = [], []
    outputs = Outputs()
    for number, raw in enumerate(data.split(b"\n"), start=1):
        try:
            text = raw.decode("utf-8-sig" if number == 1 else "utf-8").strip()
        except UnicodeDecodeError as e:
            errors.append(FormatError(path, f"not UTF-8 text (byte {e.start + 1})", number))
            continue
        if not text:
            continue
        try:
            job = check_job(parse_line(text, number, folder, storage_options))
        except _LineError as e:
            errors.append(FormatError(path, str(e), number))
            continue
        clash = outputs.add(job.writes, job)
        if clash:
            errors.append(FormatError(path, _clash_text(job, *clash), number))
            continue
        jobs.append(job)
    errors.extend(_inputs_written(path, jobs))
    errors.extend(_backend_conflicts(path, jobs))
    return jobs, sorted(errors, key=lambda e: e.line or 0)


def _given(job: Job, entry) -> tuple[str, str]:
    """(the key, the path) of the line that an entry of a job's outputs comes from: out,
    or an option that names a file it writes (annotations, coco)."""
    if entry.option.startswith("'--"):
        return entry.option.strip("'-"), entry.path
    return "out", job.out


def _shown(job: Job, entry) -> str:
    """An entry of a job's outputs as its line gives it: ``out '...'``, ``annotations
    '...'``, ``coco '...'``."""
    key, given = _given(job, entry)
    return f"{key} {given!r}"


def _clash_text(job: Job, entry, earlier, both: str, first: Job) -> str:
    text = f"{_shown(job, entry)} is also an output of line {first.line}"
    given = _given(job, entry)[1]
    if os.path.normpath(given) != both:
        text += f" (both write {both})"
    return text


def _inputs_written(path: Path, jobs: list[Job]) -> list[FormatError]:
    """An error for each job that writes over a file of any job's model."""
    from ..loading import model_files
    from ..output.targets import Inputs

    owned, seen = [], set()
    for job in jobs:
        for read in (job.model, *job.reads):
            if read not in seen:
                seen.add(read)
                owned += [(file, (job, read)) for file in model_files(read) or read_files(read)]
    inputs = Inputs(owned)
    errors = []
    for job in jobs:
        found = inputs.find(job.writes)
        if found is not None:
            entry, written, _, owner = found
            errors.append(FormatError(path, _input_text(job, entry, written, owner),
                                      job.line))
    return errors


def read_files(path: str) -> list[str]:
    """The files an option that is no model reads: the file, or a folder's images (a
    background folder)."""
    if os.path.isdir(path):
        from ..errors import SkinrenderError
        from ..variation.backgrounds import image_files

        try:
            return [os.fspath(p) for p in image_files(Path(path))]
        except SkinrenderError:        # the line's own check says what is wrong
            return []
    return [path] if os.path.lexists(path) else []


def _input_text(job: Job, entry, written: str, owner) -> str:
    """owner: (the line's Job, what it reads: its model, or another file it names)."""
    owner, read = owner
    given = _given(job, entry)[1]
    how = "" if os.path.normpath(given) == os.path.normpath(written) else \
        f" (it writes {written})"
    line = "this line" if owner.line == job.line else f"line {owner.line}"
    if read == owner.model:
        whose = "its model" if owner.line == job.line else f"the model of line {owner.line}"
        return f"{_shown(job, entry)}{how} is an input of {whose} ({read}); choose " \
               "another name"
    return f"{_shown(job, entry)}{how} is a file that {line} reads ({read}); choose " \
           "another name"


def report_problem(report: str | os.PathLike, jobs: list[Job],
                   manifest: str | os.PathLike | None = None) -> str | None:
    """Why the batch's report cannot go to ``report``: it is the manifest, a job writes
    it, or it is a file of a job's model; None when it can."""
    from ..loading import model_files
    from ..output.targets import Inputs, Outputs, file_writes, input_clash

    entries = file_writes(report, "'--report'")
    if manifest is not None and input_clash(entries, [manifest]):
        return f"{os.fspath(report)!r} is the manifest; choose another name"
    outputs = Outputs()
    for job in jobs:
        outputs.add(job.writes, job)
    clash = outputs.add(entries, None)
    if clash:
        return f"{os.fspath(report)!r} is also an output of line {clash[3].line}"
    owned = [(file, job) for job in {j.model: j for j in reversed(jobs)}.values()
             for file in model_files(job.model)]
    found = Inputs(owned).find(entries)
    if found:
        return f"{os.fspath(report)!r} is an input of the model of line {found[3].line} " \
               f"({found[3].model}); choose another name"
    return None


class _LineError(Exception):
    pass


def parse_line(text: str, number: int, folder: Path, storage_options=()) -> Job:
    """One line's JSON object as a Job (its arguments not checked yet); a URL output as it
    is (:mod:`..output.stores`)."""
    from ..output.stores import is_url

    try:
        entry = parse_json(text)
    except BadJson as e:
        raise _LineError(str(e)) from None
    if not isinstance(entry, dict):
        raise _LineError("a job is a JSON object, {\"command\": ..., \"out\": ..., ...}")
    name = entry.get("command")
    if name not in COMMANDS:
        what = "no 'command'" if name is None else f"unknown command {name!r}"
        raise _LineError(f"{what} (one of {', '.join(COMMANDS)})")
    out = entry.get("out")
    if not isinstance(out, str) or not out:
        raise _LineError("'out' must be the output's path, a string")
    options = {k: v for k, v in entry.items() if k not in ("command", "out")}
    for key in MODEL_PATHS + READ_PATHS + WRITTEN_PATHS:
        _check_path_value(key, options)
    for key in MODEL_PATHS:
        if isinstance(options.get(key), str):
            options[key] = model_path(options[key], folder)
    written = [out] + [options[key] for key in WRITTEN_PATHS if isinstance(options.get(key), str)]
    urls = any(map(is_url, written))
    written = [path for path in written if not is_url(path)]
    for key in READ_PATHS + WRITTEN_PATHS:
        if isinstance(options.get(key), str) and not is_url(options[key]):
            options[key] = os.path.join(folder, options[key])
    annotations = options.get("annotations")
    reads = tuple(options[key] for key in MODEL_PATHS[1:] + READ_PATHS
                  if isinstance(options.get(key), str))
    out = out if is_url(out) else os.path.join(folder, out)
    storage = tuple(storage_options) if name in ("walk", "play", "scene") and urls else ()
    scene = None
    if name == "scene":          # the scene file, as its first argument
        scene = options.pop("scene", None)
        if scene is not None and not isinstance(scene, str):
            raise _LineError(f"'scene' takes a scene file's path, not {json.dumps(scene)}")
        if scene is not None:
            scene = os.path.join(folder, scene)
            reads = reads + (scene,)
    args = [*option_args(name, options),
            *(f"--storage-option={key}={_option_text(value)}" for key, value in storage),
            *([] if scene is None else [scene]), "--", out]
    return Job(line=number, command=name, args=tuple(args), out=out,
               model=str(options.get("model", NO_MODEL_DEFAULT)),
               annotations=annotations if isinstance(annotations, str) else None,
               by_view=options.get("views") is not None,
               folders=folders_to_make(written, folder), reads=reads, storage=storage)


def _option_text(value) -> str:
    """A storage option's value as --storage-option reads it back."""
    return value if isinstance(value, str) else json.dumps(value)


def _check_path_value(key: str, options: dict) -> None:
    """An option that names a file takes a string (``parts`` also true or false): any
    other value would become a file's name only when the job runs."""
    if key not in options or isinstance(options[key], str) or options[key] is None:
        return
    value = options[key]
    if key == "parts" and isinstance(value, bool):
        return
    what = "true, or a parts map's path (a string)" if key == "parts" else \
        "a model's path or a bundled model's name (a string)" if key == "model" else \
        "a file's path (a string)"
    raise _LineError(f"'{key}' takes {what}, not {json.dumps(value)}")


def model_path(text: str, folder: Path) -> str:
    """--model's value: a bundled model's bare name (or ``human``) as it is (as the CLI
    reads it), a relative path from the manifest's folder."""
    from ..loading import bundled_models
    from ..people.spec import is_human

    if is_human(text) or (os.sep not in text and "/" not in text and text in bundled_models()):
        return text
    return os.path.join(folder, text)


def option_args(name: str, options: dict) -> list[str]:
    """The options as the command line gives them: ``--name=value``; a flag (true/false)
    as ``--name`` or nothing; ``weights`` true as a bare ``--weights``."""
    import click

    from .jobs import command

    by_name = {}
    for param in command(name).params:
        if isinstance(param, click.Option):
            for opt in param.opts:
                if opt.startswith("--"):
                    by_name[opt[2:]] = param
    args = []
    for key, value in options.items():
        if key in REFUSED:
            raise _LineError(f"'{key}' is not for a batch job: {REFUSED[key]}")
        option = by_name.get(key)
        flag = f"--{key}"
        if option is None:         # the command itself says there is no such option
            args.append(flag)
        elif option.is_flag:
            if not isinstance(value, bool):
                raise _LineError(f"'{key}' is a flag: true or false, not {json.dumps(value)}")
            args += [flag] if value else []
        elif isinstance(value, bool) and getattr(option, "_flag_needs_value", False):
            args += [flag] if value else []      # --weights alone: every joint
        elif isinstance(value, bool) or not isinstance(value, (str, int, float)):
            kind = {"integer range": "integer", "float range": "number"}.get(
                option.type.name, option.type.name)
            article = "an" if kind[:1].lower() in "aeiou" else "a"
            raise _LineError(f"'{key}' takes {article} {kind} value (a string or a "
                             f"number), not {json.dumps(value)}")
        else:
            args.append(f"{flag}={value}")
    return args


def check_job(job: Job) -> Job:
    """Everything the command checks before it loads the model, without running it; the
    job with what it writes (as the command tells it before loading)."""
    import click

    from ..api.targets import folders_made
    from ..cli.options import LOADER, WRITES
    from .jobs import command, error_line

    cmd = command(job.command)

    def checked(_model_name):
        raise _Checked

    try:
        with folders_made(job.folders), \
                cmd.make_context(f"skinrender {job.command}", list(job.args)) as ctx:
            ctx.meta[LOADER] = checked
            cmd.invoke(ctx)
    except _Checked:
        return dataclasses.replace(job, writes=ctx.meta.get(WRITES, ()))
    except click.exceptions.Exit as e:      # an eager option's exit (none is allowed)
        raise _LineError(f"the command ended before rendering (exit status "
                         f"{e.exit_code})") from None
    except Exception as e:       # click's usage errors, a SkinrenderError from a check
        raise _LineError(error_line(e)) from None


def _backend_conflicts(path: Path, jobs: list[Job]) -> list[FormatError]:
    """A worker process renders through one OpenGL backend: jobs cannot ask for two."""
    first = {}
    for job in jobs:
        backend = job_backend(job)
        if backend != "auto":
            first.setdefault(backend, job.line)
    if len(first) < 2:
        return []
    (one, line), (other, other_line) = sorted(first.items(), key=lambda kv: kv[1])[:2]
    return [FormatError(path, f"--backend {other}: a batch renders through one OpenGL "
                              f"backend, and line {line} asks for {one}", other_line)]


def job_backend(job: Job) -> str:
    """The --backend a job asks for ('auto' without one)."""
    for arg in job.args:
        if arg == "--":
            break
        if arg.startswith("--backend="):
            return arg.split("=", 1)[1]
    return "auto"


def batch_backend(jobs: list[Job]) -> str:
    """The one backend the jobs ask for, or 'auto'."""
    return next((b for b in map(job_backend, jobs) if b != "auto"), "auto")
