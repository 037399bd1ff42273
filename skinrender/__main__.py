"""``python -m skinrender`` and the ``skinrender`` command (see pyproject.toml)."""

import sys


def run() -> None:
    """Arm the stop state before click and the commands load, so that a Ctrl-C or SIGTERM
    from the first moment ends the command with 130 (see :mod:`.stopping`)."""
    from . import stopping

    stopping.arm()
    try:
        with stopping.deferred():      # held for the command, which checks it first
            from .cli import main
        main(prog_name="skinrender")
    except KeyboardInterrupt:
        # A second signal during the imports, or one that landed in skinrender's code
        # outside the command (the group's own lines around it): nothing is in place yet.
        stopping.hold_for_exit()       # first: a further signal cannot break the line
        sys.stderr.write("skinrender: interrupted, no output written\n")
        sys.exit(130)
    finally:
        stopping.hold_for_exit()


if __name__ == "__main__":
    run()
