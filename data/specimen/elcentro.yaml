# El Centro 1940 NS, 0-20 s, on table A carrying the two-mode specimen of two_modes.yaml
# (docs/problems.md, "Example I with a specimen"): the platen (Mt = 1500 kg, table A's) and
# the specimen's modes in one model, so the drive is compatible with the table as it is
# during the test.
#   build/bin/shaketraj solve data/specimen/elcentro.yaml
table: ../table_a.yaml
specimen: two_modes.yaml           # or inline: {modes: [{mass: 1600, frequency: 3.0, damping: 0.02}, ...]}
record:
  path: ../records/elcentro_1940_ns.csv
  format: csv
  units: g
  window: [0, 20]
prepare: {Q: [0.156, 0.395], R: 1.0}
weights:
  Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12]   # the dP weight weighs Mt a / Ap: the table acceleration
  R: 1.0e6
  P1: are                               # the ARE of the whole linearisation, modes included
bounds: {u_max: 1.5e-3, stroke: 0.245}
output: {directory: out/specimen}
drive: {rate: 1024}
