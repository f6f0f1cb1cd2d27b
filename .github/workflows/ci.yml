# The project's CI on every push: what .ci/run does on the CI machine
# (install, build, all tests, the parser tests under ASan + UBSan, fuzzing).
name: ci
on: [push, pull_request]
jobs:
  ci:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - name: .ci/run
        run: bash .ci/run
