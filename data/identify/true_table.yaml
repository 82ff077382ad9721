# The "true" table of the identification example (docs/identification.md): reference table A
# with Mt +15 %, Kl x 3, Cd -8 %, kappa -20 % and a 5 ms spool lag. SI units.
name: "true table (table A with Mt +15 %, Kl x 3, Cd -8 %, kappa -20 %, 5 ms spool lag)"
Mt: 1725          # moving mass [kg] (table A: 1500)
Ap: 0.01          # piston area [m^2]
x0: 0.25          # half stroke [m]
kappa: 8.0e8      # effective bulk modulus [Pa] (table A: 1.0e9)
Kl: 4.5e-11       # cross-piston leakage [m^3/(s Pa)] (table A: 1.5e-11)
Ps: 21.0e6        # supply pressure [Pa]
Pr: 0.0           # return pressure [Pa]
Cd: 0.5612        # discharge coefficient [-] (table A: 0.61)
rho: 870          # oil density [kg/m^3]
nu: 4.0e-5        # kinematic viscosity [m^2/s]
Rtr: 12           # laminar-turbulent transition Reynolds number [-]
w: 0.05           # port width, area gradient [m]
A_leak: 1.0e-7    # clearance area with the port closed [m^2]
delta: 1.0e-5     # half width of the smooth area transition [m]
alpha: 1.0e-4     # tanh sharpness [1/Pa]
u_max: 1.5e-3     # spool stroke [m]
valve_tau: 5.0e-3 # spool lag time constant [s] (table A: none)
