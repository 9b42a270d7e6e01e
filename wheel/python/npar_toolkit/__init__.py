"""Self-check from Python or a notebook: the NPAR course's grader, `npar-grade`, as functions.

    import npar_toolkit as npar
    report = npar.grade("a3", "out/")   # the report as a dict; in Jupyter it shows as HTML
    npar.check("a3", "out/")            # prints the text report the terminal shows

Both run the `npar-grade` binary installed with this package (the same program as on the
command line, so the same score): `grade` asks it for `--format json` and `--format html`,
`check` for `--format text`. The course repository (its `assignments/` and `fixtures/`) is found
from the current folder upward, or from `home=` / `$NPAR_HOME`.

`python -m npar_toolkit.drive A MODULE.py PHOTO OUTDIR` (module `npar_toolkit.drive`) calls the
handout's functions from a student's module on one photo and writes the files the grader reads;
`npar-grade A --python MODULE.py` does it on every fixture photo and grades them.
"""

import json
import os
import shutil
import subprocess
import sysconfig
import tempfile

__all__ = ["Report", "GraderError", "grade", "check", "grader_path"]


class GraderError(RuntimeError):
    """`npar-grade` could not grade: bad arguments, no such folder, missing fixtures (exit 2)."""


class Report(dict):
    """The grader's JSON report (keys `assignment`, `score`, `max_score`, `checks`, ...).

    In Jupyter it displays as the grader's HTML report, with the same pictures as
    `npar-grade --format html`.
    """

    def __init__(self, data, html):
        super().__init__(data)
        self._html = html

    def _repr_html_(self):
        return self._html

    @property
    def percent(self):
        """The score as a percentage of the maximum."""
        return 100.0 * self["score"] / self["max_score"] if self["max_score"] else 0.0

    def lost(self):
        """The checks that did not get full marks, as (id, status, message) tuples."""
        return [
            (c["id"], c["status"], c["message"])
            for c in self["checks"]
            if c["status"] != "passed"
        ]


def grader_path():
    """The `npar-grade` executable this package installed (or the first one on PATH)."""
    scripts = sysconfig.get_path("scripts")
    for candidate in (os.path.join(scripts, "npar-grade"), shutil.which("npar-grade")):
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    raise GraderError("npar-grade is not installed: pip install npar-toolkit")


def _run(assignment, folder, fmt, out=None, fixtures=None, home=None):
    args = [grader_path(), str(assignment), os.fspath(folder), "--format", fmt]
    if out is not None:
        args += ["--out", out]
    if fixtures is not None:
        args += ["--fixtures", os.fspath(fixtures)]
    env = dict(os.environ)
    if home is not None:
        env["NPAR_HOME"] = os.fspath(home)
    done = subprocess.run(args, capture_output=True, text=True, env=env)
    if done.returncode == 2:
        raise GraderError(done.stderr.strip() or f"npar-grade exited with status 2: {args}")
    return done


def grade(assignment, folder, *, fixtures=None, home=None):
    """Grades `folder` (one sub-folder per photo) for `assignment` ("a3", "lines", ...).

    Returns a `Report` (a dict of the JSON report). Raises `GraderError` when the grader
    cannot grade at all; a bad file is never an exception, only checks with status `error`.
    """
    data = json.loads(_run(assignment, folder, "json", fixtures=fixtures, home=home).stdout)
    with tempfile.TemporaryDirectory() as tmp:
        page = os.path.join(tmp, "report.html")
        _run(assignment, folder, "html", out=page, fixtures=fixtures, home=home)
        with open(page, encoding="utf-8") as f:
            html = f.read()
    return Report(data, html)


def check(assignment, folder, *, fixtures=None, home=None):
    """Prints the text report of `folder` for `assignment`, as `npar-grade` prints it."""
    print(_run(assignment, folder, "text", fixtures=fixtures, home=home).stdout, end="")
