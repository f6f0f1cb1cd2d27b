# Gate a pipeline on the balance / self-collision certificate: build ginga,
# retarget and check every job in scenes/ on all cores, keep the reports,
# fail the pipeline when any job fails (ginga sweep exits 1).
name: balance-gate
on: [push, pull_request]
jobs:
  sweep:
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - uses: actions/checkout@v4
      - name: Build
        run: ./tools/install-deps.sh && cmake -S . -B build -DGINGA_TESTS=OFF && cmake --build build -j"$(nproc)"
      - name: Check every job
        run: ./build/tools/ginga sweep scenes/jobs.yaml -o sweep-reports
      - name: Keep the reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: sweep-reports
          path: sweep-reports/
