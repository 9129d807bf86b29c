# The flagship: a hot swap on the Panda while it moves (the launcher's default, launch/run.sh).
# Koditschek (1987), sec. 4.2.1, Theorem 3 (eq. 20): PD plus gravity cancellation brings the arm to
# a set point from anywhere; at t = 2 s the controller swaps (LawSwitch, bounded torque jump) to
# computed torque, sec. 5.2.1, eq. 32 with h = I, which then follows a new set point given at
# t = 4 s. The plant is the rigid arm of eq. 15 that both theorems are about: joint torques in
# directly (no motor layer, no friction), with the torque limits and hard stops still on. (With the
# Panda's assumed motors, flexible joints and measured friction, both laws miss the set point: the
# wrist sticks, and the unmodelled rotor inertia upsets computed torque; flexible_joint_high_gain
# shows that side, sec. 2.2.3.)
name: hotswap_panda
description: "Panda: pd_gravity to a set point, swap to computed_torque at t = 2 s, new set point at t = 4 s"
cites: "Koditschek (1987), Theorem 3 (eq. 20), then eq. 32 (h = I)"
robot: panda
clock: lockstep
duration: 6.0
initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
plant:
  motors: false
  friction: false
  fallback: {kp: 50.0, kd: 10.0}
controller:
  law: pd_gravity
  gains:
    kp: [100, 100, 100, 100, 20, 20, 10]     # K1 [N m/rad], a diagonal
    kd: [20, 20, 20, 20, 3, 3, 1]            # K2 [N m s/rad]
  set_point: [0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.9]
events:
  - at: 2.0
    select:
      law: computed_torque
      gains: {kp: 100, kd: 20}                # [1/s^2], [1/s]: w_n = 10 rad/s, zeta = 1
  - at: 4.0
    set_point: [-0.2, -0.9, -0.1, -2.4, -0.1, 1.4, 0.6]
expect:
  final_error_below: 1.0e-3       # [rad] 2 s after the new set point
  lyapunov_non_increasing: {from: 0.0, to: 1.99, tolerance: 1.0e-3}   # Theorem 3's V, before the swap
  swaps: [{at: 2.0, law: computed_torque}]
  max_refusals: 0
  peak_torque_below: 87.0         # [N m] no joint at its torque limit
  certificate: {violations_max: 0}   # pd_gravity (Theorem 3) and computed_torque (eq. 32) alike
