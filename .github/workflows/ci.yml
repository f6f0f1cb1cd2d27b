# The project's CI on every push: what .ci/run does on the CI machine
# (install, build, all tests, lint, the parser tests under ASan + UBSan,
# fuzzing).
name: ci
on: [push, pull_request]
jobs:
  ci:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 90
    steps:
      # git before the checkout, so it is a repository (tools/lint.sh lists
      # the tracked files and the commit's changes).
      - name: git
        run: apt-get update -qq && apt-get install -y -qq --no-install-recommends git ca-certificates
      - uses: actions/checkout@v4
        with:
          fetch-depth: 2  # HEAD~1: .ci/run lints the files this commit changes
      - name: .ci/run
        run: bash .ci/run
