# Calibrate table A from the emulated trial (docs/identification.md):
#   shaketraj emulate data/identify/emulate.yaml
#   shaketraj identify data/identify/identify.yaml
table: ../table_a.yaml
measured: {path: out/identify_trial/measured.csv}
estimate: [Mt, Kl, Cd, kappa, Rtr, valve_tau]
output: {directory: out/identify}
