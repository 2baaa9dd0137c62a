# .github/workflows/egoradar.yml — gate your own ego-speed estimator on the paper suite.
#
# Copy into your repository's .github/workflows/. It builds egoradar, runs your estimator
# (here the naive example; replace `mine=…` with your program) on the 22 scenes of the paper
# suite with the limits in examples/02_ci/paper_limits.toml, fails the job when a bound fails
# (exit 1), publishes the JUnit file as test results and uploads the whole report.
name: egoradar
on: [push, pull_request]

jobs:
  bench:
    runs-on: ubuntu-latest
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4
      - uses: actions/checkout@v4
        with:
          repository: egoradar/egoradar   # where you get egoradar from
          path: egoradar
      - uses: dtolnay/rust-toolchain@stable
      - uses: Swatinem/rust-cache@v2
        with:
          workspaces: egoradar
      - name: Build egoradar
        run: cargo build --release --manifest-path egoradar/Cargo.toml -p egoradar
      # A previous run's report (e.g. from the main branch) to compare with, when there is one.
      - name: Fetch the baseline
        uses: dawidd6/action-download-artifact@v6
        continue-on-error: true
        with:
          workflow: egoradar.yml
          branch: main
          name: egoradar-report
          path: baseline
      - name: Bench my estimator
        run: |
          BASELINE=()
          if [ -f baseline/results.csv ]; then BASELINE=(--baseline baseline); fi
          egoradar/target/release/egoradar bench --realism ideal \
            --external "mine=python3 egoradar/examples/01_external_estimator/naive_doppler.py" \
            --limits egoradar/examples/02_ci/paper_limits.toml \
            --junit egoradar-junit.xml \
            "${BASELINE[@]}" \
            --out egoradar-report
      - name: Test results
        if: always()
        uses: mikepenz/action-junit-report@v4
        with:
          report_paths: egoradar-junit.xml
      - name: Upload the report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: egoradar-report
          path: |
            egoradar-report/
            egoradar-junit.xml
