# The next drive from the trial (docs/iteration.md): table A fitted to the trial first
# (iteration.identify), then the model-based step on the fitted table:
#   shaketraj iterate data/iterate/step.yaml          # -> out/iterate/step1/{identified.yaml,
#                                                     #    drive.json, trajectory.csv, summary.json}
table: ../table_a.yaml
record: {path: ../records/elcentro_1940_ns.csv, units: g, window: [0, 20]}
prepare: {Q: [0.156, 0.395], R: 1.0}
drive: out/iterate/plan/drive.json
measured: {path: out/iterate/trial/measured.csv}
iteration:
  method: model
  identify: {estimate: [Mt, Kl, Cd, kappa, Rtr, valve_tau]}
output: {directory: out/iterate/step1}
