# An example GitHub Actions workflow for a project that keeps texfrac scenes in scenes/
# and their baseline in baseline/ (see docs/ci.md). texfrac's own tools/test runs the
# `run:` steps of this file, in order, as one script against tests/ci-sample, so it
# cannot rot.
name: texfrac verify
on: [push, pull_request]
jobs:
  verify:
    runs-on: ubuntu-24.04
    env:
      TEXFRAC_SOURCE: texfrac
    steps:
      - uses: actions/checkout@v4
      - uses: actions/checkout@v4
        with:
          repository: texfrac/texfrac
          path: texfrac
      - uses: dtolnay/rust-toolchain@stable
      - name: POV-Ray 3.7 and Mitsuba 3
        run: |
          command -v povray >/dev/null || { sudo apt-get update && sudo apt-get install -y povray; }
          python3 -m venv .venv
          .venv/bin/pip install --quiet mitsuba==3.9.1 drjit==1.5.0
      - name: texfrac
        run: |
          cargo install --locked --path "$TEXFRAC_SOURCE/crates/cli"
      - name: Verify the scenes against the baseline
        run: |
          sh verify.sh
      - name: Keep the report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: texfrac-verify
          path: target/texfrac-verify
