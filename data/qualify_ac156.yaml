# Qualification to ICC-ES AC156 on table A (docs/qualify.md): the horizontal RRS for
# S_DS = 0.5 g at grade (0.5 g from 1.3 to 8.3 Hz, 0.2 g at 33.3 Hz), 5 % damped, enveloped
# within [0.9, 1.3] x RRS at 1/6 octave over 1.3-33.3 Hz by the TRS of the table's achieved
# acceleration; 5 s ramps around 20 s of strong motion. Run from the project root:
#   build/bin/shaketraj qualify data/qualify_ac156.yaml
# Paths are relative to this file.
table: table_a.yaml
rrs:
  standard: ac156                  # or points: [[f_Hz, a], ...] with units: g | m/s^2
  sds: 0.5                         # S_DS [g]
  z_over_h: 0.0                    # attachment height over building height [-]
  damping: 0.05
  band: [1.3, 33.3]                # [Hz]; AC156's by default
  tolerance: [0.9, 1.3]            # TRS / RRS
  resolution: 6                    # frequencies per octave
duration: {ramp_up: 5, strong: 20, ramp_down: 5}   # [s]
seed: 1                            # of the synthesis's phases
level: 1.0                         # factor on the RRS
weights:                           # eq. 14, SI units (the defaults of `solve`)
  Q: [1.0e4, 1.0e2, 1.0e-12, 1.0e-12]
  R: 1.0e6
  P1: are
bounds: {u_max: 1.5e-3, stroke: 0.245}
drive: {rate: 1024, command: {unit: V, full_scale: 10}}
qualify:
  level_search: {enabled: true, relative_width: 0.02}
output: {directory: out/qualify_ac156}
