#!/usr/bin/env bash
# Grades a student repository in a GitHub Actions job (see the README's "GitHub Actions").
#
# Usage: grade.sh ASSIGNMENT [FOLDER]   (FOLDER defaults to ASSIGNMENT, e.g. a1/)
#   Annotations for the checks that lost points (each with file=, at most $NPAR_ANNOTATIONS,
#   default 10, per kind, the last of them "N more" when there are more: GitHub shows 10
#   warnings and 10 errors per step), the Markdown report with the points in the job summary
#   (its pictures as links to the run's `npar-reports` artifact: a job summary cannot show
#   files of the run), the JSON / Markdown / HTML reports in $NPAR_REPORTS/<assignment>/ for
#   the artifact, and `points_<assignment>=` / `max_points_<assignment>=` in $GITHUB_OUTPUT.
# Usage: grade.sh --classroom ASSIGNMENT...
#   GitHub Classroom's reporter result of all of them in one (their tests together, their
#   maximums added) as `result=` in $GITHUB_OUTPUT.
# Needs npar-grade on PATH, NPAR_HOME at the rubrics and fixtures (the student's copy of the
# kit, where this script is tools/grade.sh), and jq and base64 (on GitHub's runners).
# Exit status: 0 graded (whatever the score), 2 the grader could not grade one of them (the
# job fails then; the others are still graded).
set -uo pipefail

if [ "${1:-}" = --classroom ]; then
  shift
  parts=()
  status=0
  for assignment in "$@"; do
    part="${RUNNER_TEMP:-/tmp}/classroom-$assignment.b64"
    if npar-grade "$assignment" "$assignment" --format classroom --out "$part"; then
      parts+=("$part")
    else
      status=2
      echo "::error title=npar-grade $assignment::npar-grade could not grade $assignment; its message is in the log above"
    fi
  done
  result=$(for part in "${parts[@]}"; do base64 -d "$part"; echo; done | jq -cs '{
      version: 1,
      status: (if length > 0 and all(.[]; .status == "pass") then "pass"
               elif any(.[]; .status == "error") then "error" else "fail" end),
      max_score: (map(.max_score) | add // 0),
      tests: (map(.tests) | add // [])
    }' | base64 -w0) || exit 2
  echo "result=$result" >> "${GITHUB_OUTPUT:-/dev/null}"
  exit "$status"
fi

assignment="${1:?usage: grade.sh ASSIGNMENT [FOLDER] | grade.sh --classroom ASSIGNMENT...}"
folder="${2:-$assignment}"
out="${NPAR_REPORTS:-npar-reports}/$assignment"
summary="${GITHUB_STEP_SUMMARY:-/dev/null}"
limit="${NPAR_ANNOTATIONS:-10}"
mkdir -p "$out"

status=0
npar-grade "$assignment" "$folder" --format json --out "$out/report.json" || status=$?
if [ "$status" -ne 0 ]; then
  echo "::error title=npar-grade $assignment::npar-grade could not grade $folder (exit status $status); its message is in the log above"
  printf '### %s: not graded\n\nnpar-grade exited with status %s; its message is in the job log.\n' \
    "$assignment" "$status" >> "$summary"
  exit "$status"
fi
npar-grade "$assignment" "$folder" --format markdown --out "$out/report.md" || exit $?
npar-grade "$assignment" "$folder" --format html --out "$out/report.html" || exit $?

# Annotations of the checks that lost points: errors (files that could not be graded) and
# warnings (measured out of range), each naming the file in the repository; per kind at most
# $limit, the last one saying how many more there are (workflow-command escaping: % CR LF in
# the message; also : and , in the properties).
jq -r --arg folder "$folder" --argjson limit "$limit" '
  def data: gsub("%"; "%25") | gsub("\r"; "%0D") | gsub("\n"; "%0A");
  def prop: data | gsub(":"; "%3A") | gsub(","; "%2C");
  def line($kind):
    "::\($kind) \(if .file then "file=\("\($folder)/\(.file)" | prop)," else "" end)title=\("\(.id) \(.score)/\(.max_score)" | prop)::\(.message | data)";
  def emit($kind; $list):
    ($list | length) as $n
    | ([$limit - 1, 0] | max) as $shown
    | if $n <= $limit then ($list[] | line($kind))
      else ($list[:$shown][] | line($kind)),
        "::\($kind) title=\("\($n - $shown) more" | prop)::\($n - $shown) more checks of \($folder) lost points (\($kind)s); the job summary lists every check."
      end;
  [.checks[] | select(.status != "passed")] as $lost
  | emit("error"; [$lost[] | select(.status == "error")]),
    emit("warning"; [$lost[] | select(.status != "error")])
' "$out/report.json" || exit $?

# The job summary: the report, its pictures as links to the run's artifacts.
if [ -n "${GITHUB_RUN_ID:-}" ]; then
  run="${GITHUB_SERVER_URL:-https://github.com}/${GITHUB_REPOSITORY:-}/actions/runs/$GITHUB_RUN_ID#artifacts"
  sed -E "s|!\[([^]]*)\]\(([^)]+)\)|[\1: \2]($run)|g" "$out/report.md" >> "$summary"
else
  sed -E 's|!\[([^]]*)\]\(([^)]+)\)|\1: `\2`|g' "$out/report.md" >> "$summary"
fi
printf '\nPictures and the HTML report: the `npar-reports` artifact of this run.\n' >> "$summary"
if [ -n "${GITHUB_OUTPUT:-}" ]; then
  jq -r --arg a "$assignment" '"points_\($a)=\(.score)\nmax_points_\($a)=\(.max_score)"' \
    "$out/report.json" >> "$GITHUB_OUTPUT"
fi
