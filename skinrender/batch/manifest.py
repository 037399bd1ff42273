"""A batch manifest: JSON Lines, one render per line, checked whole before anything runs.

A line is an object with ``command`` (walk, play, pose, export, compare), ``out`` and the
command's options by their long names (``{"command": "play", "model": "fox.glb",
"clip": "Run", "fps": 24, "out": "fox/run.gif"}``). Each becomes the command's own
command line and goes through the command's own click definition: its parsing, types
and checks, and the checks its body makes of the options before it loads a model, so a
line is refused for what the CLI would refuse, in the CLI's words. Relative paths (``out``,
``annotations`` and ``model``, but a bundled model's bare name) resolve against the
manifest's folder; no two lines write the same file. An output's folder may be missing
where the job makes it (:mod:`.folders`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..errors import FormatError
from .folders import folders_to_make
from .jobs import COMMANDS, Job

# Options the CLI has that a batch job cannot take, and why.
REFUSED = {"jobs": "a batch renders its jobs in parallel itself (skinrender batch --workers N)",
           "help": "a job renders; for a command's options, run skinrender COMMAND --help"}
NO_MODEL_DEFAULT = "ogre"      # --model's default, for which worker has it loaded


class _Checked(Exception):
    """The command got through its checks of the options to loading the model."""


def read_manifest(path: str | os.PathLike) -> tuple[list[Job], list[FormatError]]:
    """The jobs of the manifest at ``path``, and an error for each line that is not one."""
    path = Path(path)
    folder = path.resolve().parent
    try:
        data = path.read_bytes()
    except OSError as e:
        raise FormatError(path, f"cannot read: {e.strerror or e}") from None
    jobs, errors, outputs = [], [], {}
    for number, raw in enumerate(data.split(b"\n"), start=1):
        try:
            text = raw.decode("utf-8-sig" if number == 1 else "utf-8").strip()
        except UnicodeDecodeError as e:
            errors.append(FormatError(path, f"not UTF-8 text (byte {e.start + 1})", number))
            continue
        if not text:
            continue
        try:
            job = parse_line(text, number, folder)
            check_job(job)
        except _LineError as e:
            errors.append(FormatError(path, str(e), number))
            continue
        clash = _written_before(job, outputs)
        if clash:
            errors.append(FormatError(path, clash, number))
            continue
        jobs.append(job)
    errors.extend(_backend_conflicts(path, jobs))
    return jobs, sorted(errors, key=lambda e: e.line or 0)


def _written_before(job: Job, outputs: dict[str, int]) -> str | None:
    """Why the job cannot run beside the earlier lines (an output of one of them, by its
    normalized path in ``outputs``), or None, its outputs then added."""
    written = [(key, path) for key, path in (("out", job.out), ("annotations", job.annotations))
               if path is not None]
    for key, path in written:
        first = outputs.get(os.path.normpath(path))
        if first is not None:
            return f"{key} {path!r} is also an output of line {first}"
    outputs.update((os.path.normpath(path), job.line) for _, path in written)
    return None


class _LineError(Exception):
    pass


def parse_line(text: str, number: int, folder: Path) -> Job:
    """One line's JSON object as a Job (its arguments not checked yet)."""
    try:
        entry = json.loads(text, parse_constant=_no_constant)
    except ValueError as e:
        raise _LineError(f"not JSON: {getattr(e, 'msg', e)} (column "
                         f"{getattr(e, 'colno', '?')})") from None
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
    if isinstance(options.get("model"), str):
        options["model"] = model_path(options["model"], folder)
    annotations = options.get("annotations")
    written = [out] + ([annotations] if isinstance(annotations, str) else [])
    if isinstance(annotations, str):
        options["annotations"] = annotations = os.path.join(folder, annotations)
    out = os.path.join(folder, out)
    args = [*option_args(name, options), "--", out]
    return Job(line=number, command=name, args=tuple(args), out=out,
               model=str(options.get("model", NO_MODEL_DEFAULT)),
               annotations=annotations if isinstance(annotations, str) else None,
               by_view=options.get("views") is not None,
               folders=folders_to_make(written, folder))


def _no_constant(name: str):
    raise ValueError(f"{name} is not a JSON number")


def model_path(text: str, folder: Path) -> str:
    """--model's value: a bundled model's bare name as it is (as the CLI reads it), a
    relative path from the manifest's folder."""
    from ..loading import bundled_models

    if os.sep not in text and "/" not in text and text in bundled_models():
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
            raise _LineError(f"'{key}' takes a {option.type.name} value (a string or a "
                             f"number), not {json.dumps(value)}")
        else:
            args.append(f"{flag}={value}")
    return args


def check_job(job: Job) -> None:
    """Everything the command checks before it loads the model, without running it."""
    import click

    from ..api.targets import folders_made
    from ..cli.options import LOADER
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
        return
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
