# Koditschek (1987), sec. 2.2 (2.2.1): the one-link arm M th'' = tau of eq. 2 under the PD law of
# eq. 3, tau = kp (th_d - th) - kd th', brought to rest at the set point from 1.5 rad away; V of
# eq. 5, 1/2 M th'^2 + 1/2 kp e^2, never rises (V' = -kd th'^2). Gains for the Qube-Servo arm's
# M = 2.29e-4 kg m^2: w = sqrt(kp / M) = 6.6 rad/s, zeta = kd / (2 sqrt(kp M)) = 0.7; the largest
# torque, kp x 1.5 rad = 0.015 N m, stays below the 0.076 N m limit.
# Plant: the rigid arm of eq. 2 (no motor layer, no friction: Koditschek (1987)'s model).
name: pd_setpoint_pendulum
description: "1-DOF arm, PD set point (eq. 3) from 1.5 rad; V of eq. 5 non-increasing"
cites: "Koditschek (1987), sec. 2.2, eq. 3 and eq. 5"
robot: pendulum_1dof
clock: lockstep
duration: 3.0
initial_q: [1.5]
plant:
  motors: false
  friction: false
controller:
  law: pd_setpoint
  gains: {kp: 0.01, kd: 0.0021}     # [N m/rad], [N m s/rad]
  set_point: [0.0]
expect:
  final_error_below: 1.0e-3          # [rad] e(3 s) ~ 1.5 exp(-4.6 x 3) = 2e-6 in theory
  final_speed_below: 1.0e-2          # [rad/s]
  lyapunov_non_increasing: {from: 0.0, tolerance: 1.0e-6}   # rise per step <= 1e-6 V(0)
  certified: {from: 0.002}   # the first state carries the plant's start-up fallback flag
  max_refusals: 0
  swaps: []
  certificate: {violations_max: 0}
