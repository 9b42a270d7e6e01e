# Grades a student's repository for the NPAR course on every push, with plain GitHub Actions
# (no GitHub Classroom needed). This is the student kit's workflow: `npar-ref student-kit`
# writes it to the kit's .github/workflows/npar-grade.yml, beside tools/grade.sh (its grading
# script) and tools/npar_toolkit-*.whl (the student wheel: the student build of npar-grade), and
# the kit holds the rubrics and public fixtures. A repository made from the kit therefore needs
# nothing from the course repository, which stays private. Set one variable in the
# organisation or repository:
#   NPAR_ASSIGNMENTS   the assignment folders to grade, e.g. "a1" or "a1 a2"
# Each push installs npar-grade from the kit's wheel (seconds, no compile), grades, writes the
# Markdown report with the points to the job summary (pictures as links to the artifact),
# annotates the checks that lost points (with their files; GitHub shows 10 per kind and step,
# shared among the assignments, the last saying how many more), outputs points_<a> and
# max_points_<a> per assignment, and uploads the reports (HTML with images) as the
# `npar-reports` artifact. The job fails only when the grader could not grade (exit status 2),
# never for a low score. It grades the
# student's own repository against its own copy of the rubrics: feedback, not a grade the
# student cannot change (grade on a platform for that; see the course README).
# Courses still on GitHub Classroom's grading reporter set NPAR_CLASSROOM_REPORTER to "true": one
# result for all the assignments; the reporter's step turns the job red for lost points only when
# NPAR_CLASSROOM_FAIL_ON_LOST_POINTS is "true" too (else only a grader failure does).
# actions/checkout@v7 (v7.0.0, https://github.com/actions/checkout/releases/tag/v7.0.0) and
# actions/setup-python@v7 (v7.0.0, https://github.com/actions/setup-python/releases/tag/v7.0.0)
# are the current majors (looked up 2026-12-25).
name: npar-grade
"on":
  push:
  workflow_dispatch:
permissions:
  contents: read
  checks: write
jobs:
  grade:
    runs-on: ubuntu-24.04
    timeout-minutes: 20
    steps:
      - name: Check out the student's repository (a copy of the kit)
        uses: actions/checkout@v7
      - uses: actions/setup-python@v7
        with:
          python-version: "3.12"
      - name: Install npar-grade from the kit's wheel
        run: |
          set -euo pipefail
          python -m pip install --disable-pip-version-check tools/npar_toolkit-*.whl
          npar-grade --version
      - name: Grade
        id: grade
        env:
          NPAR_HOME: ${{ github.workspace }}
          NPAR_REPORTS: ${{ runner.temp }}/npar-reports
          ASSIGNMENTS: ${{ vars.NPAR_ASSIGNMENTS }}
        run: |
          set -uo pipefail
          read -ra assignments <<< "$ASSIGNMENTS"
          # GitHub shows 10 annotations per kind and step: shared among the assignments.
          count=${#assignments[@]}
          export NPAR_ANNOTATIONS=$(( count > 10 ? 1 : 10 / (count > 0 ? count : 1) ))
          status=0
          for a in "${assignments[@]}"; do
            bash tools/grade.sh "$a" || status=$?
          done
          exit "$status"
      - name: Upload the reports
        if: always()
        uses: actions/upload-artifact@v7
        with:
          name: npar-reports
          path: ${{ runner.temp }}/npar-reports
          if-no-files-found: ignore
      - name: GitHub Classroom result (optional)
        id: classroom
        if: vars.NPAR_CLASSROOM_REPORTER == 'true'
        env:
          NPAR_HOME: ${{ github.workspace }}
          ASSIGNMENTS: ${{ vars.NPAR_ASSIGNMENTS }}
        run: |
          set -uo pipefail
          read -ra assignments <<< "$ASSIGNMENTS"
          bash tools/grade.sh --classroom "${assignments[@]}"
      - name: GitHub Classroom reporter (optional)
        if: vars.NPAR_CLASSROOM_REPORTER == 'true'
        continue-on-error: ${{ vars.NPAR_CLASSROOM_FAIL_ON_LOST_POINTS != 'true' }}
        uses: classroom-resources/autograding-grading-reporter@v1
        env:
          NPAR_RESULTS: ${{ steps.classroom.outputs.result }}
        with:
          runners: npar
