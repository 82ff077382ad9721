# Paper Example I (eq. 14, docs/problems.md): El Centro 1940 NS, first 10 s, on table A.
# Run from the project root:  build/bin/shaketraj solve data/elcentro.yaml
# Paths are relative to this file; the record and its provenance are in data/records/.
table: table_a.yaml               # a file, or an inline mapping of the table keys (docs/models.md)
record:
  path: records/elcentro_1940_ns.csv
  format: csv                      # csv | at2 | column
  units: g                         # g | m/s^2 | cm/s^2
  scale: 1.0
  window: [0, 10]                  # optional; played with the ground at rest around it (ends)
prepare:                           # eq. 13 weights on position and velocity, and R
  Q: [0.156, 0.395]
  R: 1.0
weights:                           # eq. 14, SI units
  Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12]   # diagonal; a 4x4 matrix also accepted
  R: 1.0e6
  P1: are                          # or a 4x4 matrix; or replace Q/R by design: {poles: [...]}
bounds: {u_max: 1.5e-3, stroke: 0.245}
solver: {method: pronto, tolerance: 1.0e-8, max_iterations: 100}
output: {directory: out/elcentro}
