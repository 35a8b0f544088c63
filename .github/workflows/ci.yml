# CI for r3kin: lint, types, tests, and the accuracy report against Pinocchio.
#
# The report (`r3kin validate --all`) is published twice: as the job summary (Markdown) and
# as a test report (JUnit, one test case per robot and check). A failing check fails the job,
# but only after both have been published, so the failure is visible where it happened.
name: CI

on:
  push:
  pull_request:
  workflow_dispatch:

permissions:
  contents: read
  checks: write          # the JUnit test report is published as a check run
  pull-requests: write   # ... and commented on pull requests

concurrency:
  group: ci-${{ github.ref }}
  cancel-in-progress: true

jobs:
  test:
    name: tests and accuracy report (Python ${{ matrix.python }})
    runs-on: ubuntu-latest
    timeout-minutes: 20
    strategy:
      fail-fast: false
      matrix:
        python: ["3.10", "3.12"]
    env:
      PIP_DISABLE_PIP_VERSION_CHECK: "1"
      MPLBACKEND: Agg
    steps:
      - uses: actions/checkout@v4

      - uses: actions/setup-python@v5
        with:
          python-version: ${{ matrix.python }}
          cache: pip

      - name: install (r3kin with the dev, test and validate extras)
        run: python -m pip install -e ".[dev]"

      - name: ruff
        run: ruff check r3kin validation tests benchmarks

      - name: mypy
        run: mypy

      - name: tests
        run: python -m pytest --junitxml=pytest.xml

      - name: accuracy report (r3kin validate --all)
        id: validate
        if: ${{ !cancelled() }}   # also after failing tests: the report shows where
        run: |
          set +e
          r3kin validate --all --md report.md --json report.json --junit report.xml
          echo "status=$?" >> "$GITHUB_OUTPUT"

      - name: publish the report as the job summary
        if: always()
        run: |
          echo "### Python ${{ matrix.python }}" >> "$GITHUB_STEP_SUMMARY"
          if [ -f report.md ]; then cat report.md >> "$GITHUB_STEP_SUMMARY"; \
          else echo "r3kin validate wrote no report" >> "$GITHUB_STEP_SUMMARY"; fi

      - name: publish the JUnit files as a test report
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: |
            report.xml
            pytest.xml
          check_name: r3kin tests and validation (Python ${{ matrix.python }})
          detailed_summary: true
          include_passed: false

      - name: error-distribution plots (artifact)
        if: always()
        run: |
          r3kin validate --all --no-ik --samples 200 --no-progress \
            --plots validation-plots --md validation-plots/report.md > /dev/null || true

      - name: upload the reports and plots
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: validation-report-py${{ matrix.python }}
          path: |
            report.md
            report.json
            report.xml
            pytest.xml
            validation-plots/
          if-no-files-found: warn

      - name: fail when a check failed
        if: ${{ !cancelled() && steps.validate.outputs.status != '0' }}
        run: |
          echo "r3kin validate exited with status ${{ steps.validate.outputs.status }}"
          exit 1
