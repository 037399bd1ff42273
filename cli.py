"""Run skinrender from a checkout without installing it: ``python cli.py walk out.gif``."""

from skinrender.__main__ import run

if __name__ == "__main__":
    run()
