# Paper Example I (eq. 14, docs/problems.md) on the whole El Centro 1940 NS record, table A.
# Run from the project root:  build/bin/shaketraj solve data/elcentro_full.yaml
# Paths are relative to this file; the record and its provenance are in data/records/.
table: table_a.yaml
record:
  path: records/elcentro_1940_ns.csv
  format: csv
  units: g
prepare: {Q: [0.156, 0.395], R: 1.0}
weights: {Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12], R: 1.0e6, P1: are}
bounds: {u_max: 1.5e-3, stroke: 0.245}
solver: {method: pronto, tolerance: 1.0e-8, max_iterations: 100}
output: {directory: out/elcentro_full}
