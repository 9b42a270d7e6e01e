"""Self-check from Python or a notebook: the NPAR course's grader, `npar-grade`, as functions.

    import npar_toolkit as npar
    report = npar.grade("a3", "out/")   # the report as a dict; in Jupyter it shows as HTML
    npar.check("a3", "out/")            # prints the text report the terminal shows
    npar.check("a3", python="lines.py") # runs the handout's functions from lines.py first

Both run the `npar-grade` binary installed with this package (the same program as on the
command line, so the same score): `grade` asks it for `--format json` and `--format html`,
`check` for `--format text`. The rubrics and fixtures (the student kit's `assignments/` and
`fixtures/`) are found from the current folder upward, or from `home=` / `$NPAR_HOME`.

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
        # The page, or a function making it (a module's functions are only run again when
        # the report is shown).
        self._html = html

    def _repr_html_(self):
        if callable(self._html):
            self._html = self._html()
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
    raise GraderError("npar-grade is not installed: pip install the wheel in the kit's tools/")


def _run(assignment, folder, fmt, out=None, fixtures=None, home=None, python=None):
    if (folder is None) == (python is None):
        raise GraderError("give the folder of your files or python= your module, not both")
    what = ["--python", os.fspath(python)] if python is not None else [os.fspath(folder)]
    args = [grader_path(), str(assignment), *what, "--format", fmt]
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


def grade(assignment, folder=None, *, python=None, fixtures=None, home=None):
    """Grades `folder` (one sub-folder per photo) for `assignment` ("a3", "lines", ...), or,
    with `python="lines.py"`, the handout's functions from that module, run on every fixture
    photo first (`npar-grade a3 --python lines.py`).

    Returns a `Report` (a dict of the JSON report). Raises `GraderError` when the grader
    cannot grade at all; a bad file is never an exception, only checks with status `error`.
    """
    where = dict(fixtures=fixtures, home=home, python=python)
    data = json.loads(_run(assignment, folder, "json", **where).stdout)

    def page():
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "report.html")
            _run(assignment, folder, "html", out=path, **where)
            with open(path, encoding="utf-8") as f:
                return f.read()

    # A module's functions are run again only if the report is shown as HTML.
    return Report(data, page if python is not None else page())


def check(assignment, folder=None, *, python=None, fixtures=None, home=None):
    """Prints the text report of `folder` (or of the functions of the module `python`) for
    `assignment`, as `npar-grade` prints it."""
    print(_run(assignment, folder, "text", fixtures=fixtures, home=home, python=python).stdout,
          end="")
