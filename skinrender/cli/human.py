"""``--body``, ``--rig`` and ``--seed`` for ``--model human``, on every command that takes
``--model``: the wrapper turns ``--model human`` and them into one
:class:`..people.spec.HumanSpec`, which the command loads as it loads any model."""

from __future__ import annotations

import functools

import click

from ..people.spec import KEYS_HELP, RIGS, OptionError, human_spec, is_human, parse_body


def human_options(f):
    """Add --body and --rig (and --seed where the command has none) to a command whose
    --model is ``model_name``."""
    has_seed = any(p.name == "seed" for p in getattr(f, "__click_params__", ()))

    @functools.wraps(f)
    def command(*args, **kwargs):
        body, rig = kwargs.pop("body"), kwargs.pop("rig")
        seed = kwargs.get("seed") if has_seed else kwargs.pop("seed")
        if is_human(kwargs["model_name"]):
            kwargs["model_name"] = human_spec(body, rig, seed)
        elif body is not None or rig is not None or (not has_seed and seed is not None):
            given = [n for n, v in (("--body", body), ("--rig", rig),
                                    ("--seed", None if has_seed else seed)) if v is not None]
            verb = "applies" if len(given) == 1 else "apply"
            raise click.UsageError(f"{' and '.join(given)} {verb} to --model human only")
        return f(*args, **kwargs)

    if not has_seed:
        command = click.option("--seed", type=click.IntRange(min=0), default=None,
                               metavar="S",
                               help="With --model human --body random: the person drawn "
                                    "(same seed, same person).")(command)
    command = click.option("--rig", type=click.Choice(RIGS), default=None,
                           help="With --model human: MakeHuman's rig (default cmu_mb).")(command)
    return click.option("--body", type=BodyType(), default=None,
                        help=f"With --model human: the person, as Anny's phenotypes {KEYS_HELP},"
                             " or 'random' (drawn with --seed).")(command)


class BodyType(click.ParamType):
    """--body's text, checked as it is read (a bad value is a usage error at once)."""

    name = "KEY=VALUE,...|random"

    def convert(self, value, param, ctx):
        try:
            parse_body(value)
        except OptionError as e:
            self.fail(e.problem, param, ctx)
        return value
