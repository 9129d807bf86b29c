# Koditschek (1987), sec. 5.2.1, eq. 32 with h = I: computed torque,
# tau = M (q_d'' + Kd (q_d' - q') + Kp (q_d - q)) + B q' + k, makes every joint's error an
# independent linear system e'' + Kd e' + Kp e = 0 (here w_n = 10 rad/s, zeta = 1), with
# V = 1/2 e'^T e' + 1/2 e^T Kp e. On the Panda, a step of the set point at t = 0 and another at
# t = 2 s. Plant: the rigid arm (no motors, no friction).
name: computed_torque_panda
description: "Panda, computed torque (eq. 32) through two set-point steps"
cites: "Koditschek (1987), sec. 5.2.1, eq. 32 (h = I)"
robot: panda
clock: lockstep
duration: 4.0
initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
plant:
  motors: false
  friction: false
controller:
  law: computed_torque
  gains: {kp: 100, kd: 20}               # [1/s^2], [1/s]
  set_point: [0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.9]
events:
  - at: 2.0
    set_point: [-0.3, -0.9, -0.2, -2.5, -0.2, 1.3, 0.5]
expect:
  final_error_below: 1.0e-3              # [rad] the error falls as (1 + 10 t) exp(-10 t)
  lyapunov_non_increasing: {from: 2.01, tolerance: 1.0e-3}
  peak_torque_below: 87.0
  max_refusals: 0
  swaps: []
  certificate: {violations_max: 0}
