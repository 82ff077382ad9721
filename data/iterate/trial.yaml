# The plan played open loop on the "true" table (table A with Mt +15 %, Kl x 3, Cd -8 %,
# kappa -20 % and a 5 ms spool lag), 1 % noise on x, a and dP (docs/iteration.md):
#   shaketraj emulate data/iterate/trial.yaml         # -> out/iterate/trial/measured.csv
# For the next trial, play the next drive: -o out/iterate/trial2 and
#   drive: {file: out/iterate/step1/drive.json}
table: ../identify/true_table.yaml
drive: {file: out/iterate/plan/drive.json}
noise: {fraction: 0.01, seed: 100}
output: {directory: out/iterate/trial}
