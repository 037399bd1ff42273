"""The ``skinrender`` group: one-line errors, exit codes, and stopping on a signal."""

from __future__ import annotations

import signal
import sys
import warnings

import click

from ..errors import SkinrenderError

# The start of numpy's floating-point warnings (RuntimeWarning), matched without importing
# numpy, which `skinrender --help` must not pay for.
FP_WARNING = r"(overflow|underflow|divide by zero|invalid value) encountered"


class Main(click.Group):
    """Turns SkinrenderError, usage errors and interruptions into one-line messages."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        try:
            code = super().main(args, prog_name, complete_var, False, **extra)
        except click.UsageError as e:
            hint = f" (try '{e.ctx.command_path} --help')" if e.ctx is not None else ""
            click.echo(f"skinrender: error: {e.format_message().rstrip('.')}{hint}", err=True)
            sys.exit(e.exit_code)
        except click.ClickException as e:
            click.echo(f"skinrender: error: {e.format_message()}", err=True)
            sys.exit(e.exit_code)
        except click.Abort:
            click.echo("skinrender: interrupted, no output written", err=True)
            sys.exit(130)
        sys.exit(code if isinstance(code, int) else 0)

    def invoke(self, ctx):
        previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        try:
            with warnings.catch_warnings():
                # numpy's floating-point warnings ("overflow encountered in multiply", ...)
                # become errors: a result they spoil is never written, nor are they printed
                # as multi-line warnings.
                warnings.filterwarnings("error", category=RuntimeWarning, message=FP_WARNING)
                return super().invoke(ctx)
        except SkinrenderError as e:
            click.echo(f"skinrender: error: {e}", err=True)
            ctx.exit(1)
        except RuntimeWarning as e:
            click.echo(f"skinrender: error: numerical failure ({e}): the model's numbers are "
                       "beyond what can be computed", err=True)
            ctx.exit(1)
        except KeyboardInterrupt:
            click.echo("skinrender: interrupted, no output written", err=True)
            ctx.exit(130)
        finally:
            signal.signal(signal.SIGTERM, previous)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


class StopRequest:
    """Ctrl-C or SIGTERM during a walk: finish the frame in hand, then stop cleanly.

    Raising at once could land inside an OpenGL call and leave the context unusable for
    the cleanup; a second signal still stops at once.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.requested = False

    def __enter__(self) -> "StopRequest":
        self._previous = {s: signal.signal(s, self._handle) for s in self.SIGNALS}
        return self

    def __exit__(self, *exc) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)

    def _handle(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def check(self) -> None:
        """Raise KeyboardInterrupt if a stop was asked for."""
        if self.requested:
            raise KeyboardInterrupt


@click.group(cls=Main, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="skinrender", prog_name="skinrender")
def main():
    """Render skeletal animation offscreen: skinned models to GIFs and PNGs."""
