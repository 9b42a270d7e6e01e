#!/usr/bin/env bash
# Grades one assignment folder of a student repository in a GitHub Actions job (see the
# README's "GitHub Actions"): annotations for every check that lost points, the Markdown report
# with the points in the job summary, the JSON / Markdown / HTML reports in
# $NPAR_REPORTS/<assignment>/ for the artifact, and `points=` / `max_points=` in $GITHUB_OUTPUT.
#
# Usage: grade.sh ASSIGNMENT [FOLDER]   (FOLDER defaults to ASSIGNMENT, e.g. a1/)
# Needs npar-grade on PATH, NPAR_HOME at the rubrics and fixtures (the student's copy of the
# kit, where this script is tools/grade.sh), and jq (on GitHub's runners).
# Exit status: npar-grade's: 0 graded, 2 the grader could not grade (the job fails then).
set -uo pipefail
assignment="${1:?usage: grade.sh ASSIGNMENT [FOLDER]}"
folder="${2:-$assignment}"
out="${NPAR_REPORTS:-npar-reports}/$assignment"
summary="${GITHUB_STEP_SUMMARY:-/dev/null}"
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

# One annotation per check that lost points (workflow-command escaping: % CR LF in the
# message; also : and , in the title).
jq -r '
  def data: gsub("%"; "%25") | gsub("\r"; "%0D") | gsub("\n"; "%0A");
  def prop: data | gsub(":"; "%3A") | gsub(","; "%2C");
  .checks[] | select(.status != "passed")
  | "::\(if .status == "error" then "error" else "warning" end) title=\("\(.id) \(.score)/\(.max_score)" | prop)::\(.message | data)"
' "$out/report.json" || exit $?

cat "$out/report.md" >> "$summary"
printf '\nImages and the HTML report: the `npar-reports` artifact of this run.\n' >> "$summary"
if [ -n "${GITHUB_OUTPUT:-}" ]; then
  jq -r '"points=\(.score)\nmax_points=\(.max_score)"' "$out/report.json" >> "$GITHUB_OUTPUT"
fi
