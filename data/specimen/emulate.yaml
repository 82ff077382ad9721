# A 20 s white-noise run on table A carrying the one-mode specimen of one_mode.yaml
# (docs/identification.md, "A specimen"): band-limited noise 0.5-40 Hz of RMS 0.15 u_max under
# a 1 Hz displacement servo, 1 % noise on x, a and dP.
#   build/bin/shaketraj emulate data/specimen/emulate.yaml
table: ../table_a.yaml
specimen: one_mode.yaml
drive: {random: {duration: 20, rate_hz: 1000, f_min: 0.5, f_max: 40, rms: 2.25e-4, fade: 0.5, seed: 21}}
servo: {kp: 0.0133}
noise: {fraction: 0.01, seed: 22}
output: {directory: out/specimen_trial}
