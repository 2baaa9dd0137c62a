# .gitlab-ci.yml — gate your own ego-speed estimator on the paper suite.
#
# Builds egoradar, runs your estimator (here the naive example; replace `mine=…` with your
# program) on the 22 scenes of the paper suite with the limits in
# examples/02_ci/paper_limits.toml. The job fails when a bound fails (exit 1); GitLab shows the
# JUnit file in the merge request's test report and keeps the report as an artifact.
egoradar-bench:
  image: rust:1-bookworm
  variables:
    EGORADAR_REF: main
  before_script:
    - apt-get update && apt-get install -y --no-install-recommends python3
    - git clone --depth 1 --branch "$EGORADAR_REF" "$EGORADAR_REPO" egoradar   # where you get egoradar from
    - cargo build --release --manifest-path egoradar/Cargo.toml -p egoradar
  script:
    # The last main-branch report as baseline, when there is one (needs a read_api token).
    - >
      curl -sfL --header "JOB-TOKEN: $CI_JOB_TOKEN" -o baseline.zip
      "$CI_API_V4_URL/projects/$CI_PROJECT_ID/jobs/artifacts/main/download?job=egoradar-bench"
      && unzip -q baseline.zip -d baseline-zip && mv baseline-zip/egoradar-report baseline || true
    - BASELINE=""; if [ -f baseline/results.csv ]; then BASELINE="--baseline baseline"; fi
    - >
      egoradar/target/release/egoradar bench --realism ideal
      --external "mine=python3 egoradar/examples/01_external_estimator/naive_doppler.py"
      --limits egoradar/examples/02_ci/paper_limits.toml
      --junit egoradar-junit.xml
      $BASELINE
      --out egoradar-report
  artifacts:
    when: always
    paths:
      - egoradar-report/
      - egoradar-junit.xml
    reports:
      junit: egoradar-junit.xml
