# Calibrate the specimen's mode from the emulated trial (docs/identification.md, "A specimen"):
# the `specimen:` block gives the mode and its initial guess, 30 % to 50 % off the truth.
#   build/bin/shaketraj emulate data/specimen/emulate.yaml
#   build/bin/shaketraj identify data/specimen/identify.yaml
table: ../table_a.yaml
specimen: {name: "one-mode specimen, guessed", modes: [{mass: 1200, frequency: 7.5, damping: 0.02}]}
measured: {path: out/specimen_trial/measured.csv}
estimate: [mode1.mass, mode1.frequency, mode1.damping]   # or: mode1 (all three)
output: {directory: out/specimen_identify}
