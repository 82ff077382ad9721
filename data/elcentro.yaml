# Paper Example I: El Centro 1940 NS, first 10 s, on table A (SPEC §2.2).
# Run from the project root:  build/bin/shaketraj solve data/elcentro.yaml
# The record is not shipped with the project: it lives in ../shared/data/ next to the
# repository (see data/README.md); without it, solve stops with an error at record.path.
table: data/table_a.yaml          # a file, or an inline mapping of the SPEC §4 symbols
record:
  path: ../shared/data/elcentro_1940_ns/elcentro_1940_ns.csv
  format: csv                      # csv | at2 | column
  units: g                         # g | m/s^2 | cm/s^2
  scale: 1.0
  window: [0, 10]                  # optional; eq. 13 runs on the whole record first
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
