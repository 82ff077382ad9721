# A record suite: the check of every record on table A (docs/batch.md).
# Run from the project root:  build/bin/shaketraj batch data/suite.yaml
# Paths are relative to this file.
table: table_a.yaml
records:
  - {path: synthetic_default.csv, units: g, window: [0, 6], name: synthetic_0-6s}
  - {path: synthetic_default.csv, units: g, window: [6, 12], name: synthetic_6-12s}
  - {path: records/elcentro_1940_ns.csv, units: g, window: [0, 10], name: elcentro_0-10s}
prepare: {Q: [0.156, 0.395], R: 1.0}
weights:
  Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12]
  R: 1.0e6
  P1: are
bounds: {u_max: 1.5e-3, stroke: 0.245}
solver: {method: pronto, tolerance: 1.0e-8, max_iterations: 100}
check: {scale_search: {relative_width: 0.05}}
batch: {threads: 0}
output: {directory: out/suite}
