# The online trial of docs/online.md: El Centro 1940 NS, 0-20 s, planned on the nominal
# table A and played on the "true" table of the identification example (table A with Mt
# +15 %, Kl x 3, Cd -8 %, kappa -20 % and a 5 ms spool lag), 1 % measurement noise. The
# estimator learns during a 5 s low-level lead-in, then re-plans every 0.25 s. Run from the
# project root (about 30 s, paced by the wall clock):
#   shaketraj online data/online/elcentro.yaml        # -> out/online/{trial.csv, plans.csv,
#                                                     #    summary.json, online.png}
table: ../table_a.yaml
record: {path: ../records/elcentro_1940_ns.csv, units: g, window: [0, 20]}
prepare: {Q: [0.156, 0.395], R: 1.0}
ends: {lead_in: 2, settle: 2}
plant:
  table: ../identify/true_table.yaml
  noise: {fraction: 0.01, seed: 7}
online:
  kp: 0.0133                    # the 1 Hz displacement servo of the white-noise test (identify)
  estimate: [Mt, Kl, Cd, kappa, valve_tau]
  lead_in: {seconds: 5, level: 0.05}
  pace: realtime
output: {directory: out/online}
