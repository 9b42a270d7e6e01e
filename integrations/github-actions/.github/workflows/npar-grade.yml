# Grades a student's repository for the NPAR course on every push, with plain GitHub Actions
# (no GitHub Classroom needed). Copy this file into the assignment's template repository as
# .github/workflows/npar-grade.yml and set two variables in the organisation or repository:
#   NPAR_COURSE_REPOSITORY  owner/name of the course's copy of the toolkit, whose latest
#                           release carries the wheel (npar_toolkit-*.whl, `maturin build`)
#   NPAR_ASSIGNMENTS        the assignment folders to grade, e.g. "a1" or "a1 a2"
# Each push installs the prebuilt CLIs from that wheel (seconds, no compile), grades, writes
# the Markdown report with the points to the job summary, annotates every check that lost
# points, and uploads the reports (HTML with images) as the `npar-reports` artifact. The job
# fails only when the grader could not grade (exit status 2), never for a low score.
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
      - name: Check out the student's repository
        uses: actions/checkout@v6
        with:
          path: student
      - name: Check out the course toolkit (rubrics and fixtures)
        uses: actions/checkout@v6
        with:
          repository: ${{ vars.NPAR_COURSE_REPOSITORY }}
          path: npar-course
      - uses: actions/setup-python@v6
        with:
          python-version: "3.12"
      - name: Install npar-grade from the course's wheel
        env:
          GH_TOKEN: ${{ github.token }}
          COURSE: ${{ vars.NPAR_COURSE_REPOSITORY }}
        run: |
          set -euo pipefail
          gh release download --repo "$COURSE" --pattern 'npar_toolkit-*.whl' --dir "$RUNNER_TEMP/wheel"
          python -m pip install --disable-pip-version-check "$RUNNER_TEMP"/wheel/npar_toolkit-*.whl
          npar-grade --version
      - name: Grade
        id: grade
        working-directory: student
        env:
          NPAR_HOME: ${{ github.workspace }}/npar-course
          NPAR_REPORTS: ${{ github.workspace }}/npar-reports
          ASSIGNMENTS: ${{ vars.NPAR_ASSIGNMENTS }}
        run: |
          set -uo pipefail
          status=0
          for a in $ASSIGNMENTS; do
            bash "$NPAR_HOME/integrations/github-actions/grade.sh" "$a" || status=$?
          done
          exit "$status"
      - name: Upload the reports
        if: always()
        uses: actions/upload-artifact@v7
        with:
          name: npar-reports
          path: npar-reports
          if-no-files-found: ignore
      - name: GitHub Classroom result (optional)
        id: classroom
        if: vars.NPAR_CLASSROOM_REPORTER == 'true'
        working-directory: student
        env:
          NPAR_HOME: ${{ github.workspace }}/npar-course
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
