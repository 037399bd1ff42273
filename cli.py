"""Run skinrender from a checkout without installing it: ``python cli.py walk out.gif``."""

from skinrender.cli import main

if __name__ == "__main__":
    main(prog_name="skinrender")
