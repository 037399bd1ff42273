"""``python -m skinrender.build [ROOT] [--only NAME]``: the same as ``skinrender build-assets``."""

import sys

from ..cli import main

main(["build-assets", *sys.argv[1:]], prog_name="python -m skinrender.build")
