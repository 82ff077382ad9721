# The specimen of the identification example (docs/identification.md, "A specimen"): one mode,
# 800 kg at 6 Hz with 4 % damping, the "truth" the emulated trial is played with.
name: "one-mode specimen (800 kg at 6 Hz, 4 %)"
modes:
  - {mass: 800, frequency: 6.0, damping: 0.04}
