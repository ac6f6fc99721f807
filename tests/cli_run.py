"""The command line run in this process, for the CLI tests."""

import io

from photolib.cli import main


def run(argv):
    """``python -m photolib ARGV`` in this process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    code = main([str(a) for a in argv], stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()
