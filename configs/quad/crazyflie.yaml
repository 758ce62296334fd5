# Crazyflie 2.x (CF2X) — the one parameter file for the simulated quadrotor.
# Sources: docs/method.md#references (the CF2X model used by
# gym-pybullet-drones / Genesis: cf2x.urdf), units exactly as published (rpm-based kf, km).
# Every key is required; unknown keys are an error. Override by passing another file
# (sim::loadQuadParams) or by setting SWARM_QUAD_PARAMS.
mass_kg: 0.027
inertia_kg_m2: [1.4e-5, 1.4e-5, 2.17e-5]   # principal, body FLU x, y, z
arm_m: 0.0397
kf_N_per_rpm2: 3.16e-10
km_Nm_per_rpm2: 7.94e-12
# Hover speed is derived, not stored: Omega_hover = sqrt(m*g / (4*kf)).
# With g = 9.81 that is 14475.8 rpm; the published 14468.43 rpm is the same formula with
# g = 9.8 (0.1 % thrust difference). We keep g = 9.81 and the derived value so that
# u = 0 hovers exactly.
gravity_m_s2: 9.81
# First-order rotor lag. 0.072 s: system identification of a Crazyflie in
# gym-pybullet-drones PR #219 (docs/method.md#references); RLtools' L2F assumes 0.15 s.
motor_tau_s: 0.072
# Linear drag F = -diag(d) * v in the world frame. Values: the rotor-induced drag
# coefficients of gym-pybullet-drones (9.1785e-7 xy, 10.311e-7 z, N s/m per rpm) times the
# summed hover rpm (4 * 14468), i.e. the drag at hover, held constant.
drag_N_s_per_m: [0.0531, 0.0531, 0.0597]
action_scale: 0.8        # c in Omega = (1 + c*u) * Omega_hover (paper, Genesis)
max_rpm: 21702           # published CF2X maximum; note 1.8 * hover exceeds it
clamp_max_rpm: false     # the paper's mapping is used unclamped by default
