# A two-mode specimen on the platen (docs/models.md, "The specimen"): the first two modes of a
# small frame, each a base-excited linear oscillator with its modal mass, fixed-base
# frequency and damping ratio. Its rigid parts (base plate, fixtures) belong in the table's Mt.
name: "two-mode frame (1600 kg at 3.0 Hz, 2 %; 400 kg at 11 Hz, 3 %)"
modes:
  - {mass: 1600, frequency: 3.0, damping: 0.02}
  - {mass: 400, frequency: 11.0, damping: 0.03}
