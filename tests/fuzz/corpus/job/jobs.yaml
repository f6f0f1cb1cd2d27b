# Every shipped job: what ginga sweep checks in CI (.github/workflows/balance-gate.yml).
jobs:
  - samba_mini.yaml
  - charleston_mini.yaml
  - samba_h.yaml
  - charleston_h.yaml
