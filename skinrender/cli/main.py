"""The ``skinrender`` group: one-line errors, exit codes, and stopping on a signal."""

from __future__ import annotations

import os
import sys

import click

from .. import stopping
from ..api.options import OptionError
from ..errors import SkinrenderError, numerical_failures


# The API's options whose command-line flag is not their name with dashes.
FLAGS = {"foot_lock": "no-foot-lock"}


def usage_error(e: OptionError, ctx: click.Context | None = None) -> click.BadParameter:
    """An API OptionError as the usage error click would give for the option: "Invalid
    value for '--size': ..." (OUT for the output)."""
    hint = " and ".join("OUT" if name == "out" else
                        f"'--{FLAGS.get(name, name.replace('_', '-'))}'" for name in e.names)
    return click.BadParameter(e.problem, ctx=ctx, param_hint=hint)


class Command(click.Command):
    """A command whose API OptionErrors are usage errors (exit 2), also when the batch
    invokes it directly."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except OptionError as e:
            raise usage_error(e, ctx) from None


class Main(click.Group):
    """Turns SkinrenderError, usage errors, running out of memory and interruptions into
    one-line messages and exit codes (1 errors, 2 usage, 130 interrupted).

    A command runs with the stop state armed (:mod:`..stopping`): a Ctrl-C or SIGTERM
    ends it with 130 wherever it lands, also when a library swallowed the interruption.
    """

    command_class = Command

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        with stopping.armed():
            try:
                code = self._run(args, prog_name, complete_var, **extra)
            except KeyboardInterrupt:    # landed in these lines, outside invoke's handling
                stopping.settle()         # decided: a further signal is only recorded
                code = interrupted()
            stopping.settle()
        sys.exit(code)

    def _run(self, args, prog_name, complete_var, **extra) -> int:
        try:
            code = super().main(args, prog_name, complete_var, False, **extra)
        except click.Abort:                  # a KeyboardInterrupt while click parsed
            return interrupted()
        except click.UsageError as e:
            if stopping.requested():
                return interrupted()
            hint = f" (try '{e.ctx.command_path} --help')" if e.ctx is not None else ""
            return error(f"{e.format_message().rstrip('.')}{hint}", e.exit_code)
        except click.ClickException as e:
            return interrupted() if stopping.requested() else error(e.format_message(),
                                                                    e.exit_code)
        code = code if isinstance(code, int) else 0
        if code == 0 and stopping.requested() and not stopping.written():
            return interrupted()             # a stop that some library swallowed
        return code

    def invoke(self, ctx):
        try:
            stopping.check()                 # a stop that came while Python started
            with numerical_failures():
                return super().invoke(ctx)
        except KeyboardInterrupt:
            stopping.settle()             # decided: a further signal is only recorded
            ctx.exit(interrupted())
        except MemoryError as e:
            ctx.exit(interrupted() if stopping.requested() else out_of_memory(e))
        except SkinrenderError as e:      # a scene file's bad value is a usage error
            ctx.exit(interrupted() if stopping.requested()
                     else error(str(e), getattr(e, "exit_code", 1)))
        except Exception:
            if stopping.requested():  # say, a module left half imported by a swallowed stop
                ctx.exit(interrupted())
            raise


# Characters of one run of the input that an error line repeats: a path (PATH_MAX) whole.
LONGEST_ECHO = 4096


def shortened(message: str) -> str:
    """``message`` with any run of more than :data:`LONGEST_ECHO` characters without a
    space and without a path's separator (a value as it was given) cut down to its ends
    and its length: a 100 kB option is not echoed whole, a path is."""
    import re

    def cut(match) -> str:
        text = match.group(0)
        if "/" in text or os.sep in text:      # a path: named whole, however long
            return text
        return f"{text[:200]}...({len(text) - 240} more characters)...{text[-40:]}"

    return re.sub(r"\S{%d,}" % (LONGEST_ECHO + 1), cut, message)


def error(message: str, code: int) -> int:
    click.echo(f"skinrender: error: {shortened(message)}", err=True)
    return code


def interrupted() -> int:
    if stopping.written():    # only a command of several outputs gets here (build-assets)
        click.echo("skinrender: interrupted; the files written before the stop are kept",
                   err=True)
    else:
        click.echo("skinrender: interrupted, no output written", err=True)
    return 130


def out_of_memory(e: MemoryError) -> int:
    return error(out_of_memory_message(e), 1)


def out_of_memory_message(e: MemoryError, processes: str = "--jobs") -> str:
    """What to say of a MemoryError; ``processes``: the option that sets how many
    processes render (a batch's is --workers)."""
    detail = f" ({e})" if str(e) else ""
    return f"out of memory{detail}: free some memory, or try a smaller --size or fewer " \
           f"{processes}"


@click.group(cls=Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="skinrender", prog_name="skinrender")
def main():
    """Render skeletal animation offscreen: skinned models to GIFs and PNGs."""
