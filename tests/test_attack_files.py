"""Round 6 of the promises under attack (issue 23, item 4): `--model human`'s cache,
the dataset file formats and URL outputs as a hostile user would feed them, each defect
found reproduced as the report gives it (docs/errors.md is the standard)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from skinrender.cli import main


def run(*args, env=None):
    return CliRunner(env=env).invoke(main, [str(a) for a in args], prog_name="skinrender")


def one_line_error(result, *words, code=1):
    """The result is one line of error naming ``words``, exit ``code``, no traceback."""
    assert result.exit_code == code, result.output
    assert "Traceback" not in result.output, result.output
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("skinrender: error: "), result.output
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


# -- URL outputs ----------------------------------------------------------------------

@pytest.mark.parametrize("url", ["s3://", "s3:///", "memory://"])
def test_a_url_that_names_no_bucket_is_refused_not_written_as_a_local_folder(
        url, tmp_path, monkeypatch):
    # `walk s3://` wrote its frames into a local folder named 's3:' (the check of the
    # store stripped the slashes, leaving a local path) and exited 0
    monkeypatch.chdir(tmp_path)
    result = run("walk", "--frames", "2", "--size", "16x16", url)
    one_line_error(result, repr(url)[1:-1], "names no bucket", code=2)
    assert list(tmp_path.iterdir()) == []
