# A 20 s white-noise characterisation run on the true table (docs/identification.md):
# band-limited noise 0.5-40 Hz of RMS 0.15 u_max under a 1 Hz displacement servo
# (kp = 2 pi u_max / no-load velocity of table A), 1 % noise on x, a and dP.
#   shaketraj emulate data/identify/emulate.yaml
table: true_table.yaml
drive: {random: {duration: 20, rate_hz: 1000, f_min: 0.5, f_max: 40, rms: 2.25e-4, fade: 0.5, seed: 11}}
servo: {kp: 0.0133}
noise: {fraction: 0.01, seed: 12}
output: {directory: out/identify_trial}
