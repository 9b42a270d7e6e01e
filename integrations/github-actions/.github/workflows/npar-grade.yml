# Grades a student's repository for the NPAR course on every push, with plain GitHub Actions
# (no GitHub Classroom needed). This is the student kit's workflow: `npar-ref student-kit`
# writes it to the kit's .github/workflows/npar-grade.yml, beside tools/grade.sh (its grading
# script) and tools/npar_toolkit-*.whl (the student wheel: the student build of npar-grade), and
# the kit holds the rubrics and public fixtures. A repository made from the kit therefore needs
# nothing from the course repository, which stays private. Set one variable in the
# organisation or repository:
#   NPAR_ASSIGNMENTS   the assignment folders to grade, e.g. "a1" or "a1 a2"
# Each push installs npar-grade from the kit's wheel (seconds, no compile), grades, writes the
# Markdown report with the points to the job summary, annotates every check that lost points,
# and uploads the reports (HTML with images) as the `npar-reports` artifact. The job fails only
# when the grader could not grade (exit status 2), never for a low score. It grades the
# student's own repository against its own copy of the rubrics: feedback, not a grade the
# student cannot change (grade on a platform for that; see the course README).
# Courses still on GitHub Classroom's grading reporter set NPAR_CLASSROOM_REPORTER to "true".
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
        uses: actions/checkout@v6
      - uses: actions/setup-python@v6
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
          status=0
          for a in $ASSIGNMENTS; do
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
          ASSIGNMENT: ${{ vars.NPAR_ASSIGNMENTS }}
        run: |
          set -euo pipefail
          npar-grade "$ASSIGNMENT" "$ASSIGNMENT" --format classroom --out "$RUNNER_TEMP/classroom.b64"
          echo "result=$(cat "$RUNNER_TEMP/classroom.b64")" >> "$GITHUB_OUTPUT"
      - name: GitHub Classroom reporter (optional)
        if: vars.NPAR_CLASSROOM_REPORTER == 'true'
        uses: classroom-resources/autograding-grading-reporter@v1
        env:
          NPAR_RESULTS: ${{ steps.classroom.outputs.result }}
        with:
          runners: npar
