# The plan of the drive-iteration walk-through (docs/iteration.md): El Centro 1940 NS,
# 0-20 s, on the nominal table A, its drive at 1 kHz. Run from the project root:
#   shaketraj solve data/iterate/plan.yaml            # -> out/iterate/plan/drive.json
table: ../table_a.yaml
record: {path: ../records/elcentro_1940_ns.csv, units: g, window: [0, 20]}
prepare: {Q: [0.156, 0.395], R: 1.0}
drive: {rate: 1000}
output: {directory: out/iterate/plan}
