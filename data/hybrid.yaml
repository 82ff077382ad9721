# Paper Example II (eq. 17, docs/problems.md): periodic compatible trajectory of table A's pressures
# for hybrid simulation of the two-story building driven at 2 Hz. `shaketraj periodic
# data/hybrid.yaml`; schema in docs/hybrid.md.
table: data/table_a.yaml
building: {m1: 1000, m2: 500, k1: 1.0e6, k2: 5.0e5, c1: 600, c2: 300}
excitation: {w0: 2000, Omega: 12.566370614359172}   # rad/s
weights: {Q: [1.0e-12, 1.0e-12], R: 1.0e6, P1: are}  # on (dP, sP); or a 2x2 matrix
bounds: {u_max: 1.5e-3}
periodic: {method: newton, tolerance: 1.0e-8, initial: [2.0e5, 0.0]}  # newton | picard | optimum
output: {directory: out/hybrid}
