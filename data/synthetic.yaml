# The default example: the shipped synthetic record (data/synthetic_default.csv: 20 s,
# PGA 0.3 g, Clough-Penzien, made by `shaketraj synth`) on table A, whole record.
# Run from the project root:  build/bin/shaketraj solve data/synthetic.yaml
# Paths are relative to this file; the schema is in docs/config.md.
table: table_a.yaml
record:
  path: synthetic_default.csv
  format: csv
  units: g
prepare:
  Q: [0.156, 0.395]
  R: 1.0
weights:
  Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12]
  R: 1.0e6
  P1: are
bounds: {u_max: 1.5e-3, stroke: 0.245}
solver: {method: pronto, tolerance: 1.0e-8, max_iterations: 100}
output: {directory: out/synthetic}
