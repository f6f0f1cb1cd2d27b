# A documented bad case.
dance:
  reference: samba
  sesconds: 10
  resolutionep checks (.github/workflows/balanton_h.yamility: false
  seed: 1
  # At de samba_h.yaml  - charleston_h.yamility: false
  seed: 1
  # At 0.6 of : 4
  variability: false
? seed: 1
robot: ../models/