"""``python -m skinrender.build [ROOT]``: regenerate the bundled models."""

import sys

from . import build_assets

if __name__ == "__main__":
    root = sys.argv[1] if len(sys.argv) > 1 else "assets"
    for folder in build_assets(root):
        print(f"wrote {folder}")
