# The arm of the fault tests (tests/safety, docs/safety.md): the two-link vertical arm under PD plus
# gravity cancellation (Koditschek (1987), sec. 4.2.1, Theorem 3, eq. 20) at 1 kHz in realtime,
# separate processes. Gains for w ~ 9 rad/s and zeta ~ 0.9 (M11 = 0.364 kg m^2 at q = 0, M22 ~
# 6.6e-3 kg m^2); the largest torque, kp1 x 0.8 rad = 24 N m, stays far below the 150 N m limit. The
# rigid arm of eq. 15 (no motors, no friction), so V = 1/2 e'K1 e + 1/2 q''M q' never rises when
# every command arrives. The tests override the duration and, for the kill test, the set point of
# each controller session.
name: safety_2link
description: "2-link arm, PD + gravity (Theorem 3) in realtime: the arm of the fault tests"
cites: "Koditschek (1987), sec. 4.2.1, Theorem 3, eq. 20"
robot: planar_2link
clock: realtime
duration: 2.5
initial_q: [0.0, 0.0]
plant:
  motors: false
  friction: false
  fallback: {kp: 20.0, kd: 4.0}
controller:
  law: pd_gravity
  gains:
    kp: [30.0, 0.6]      # K1 [N m/rad]
    kd: [6.0, 0.12]      # K2 [N m s/rad]
  set_point: [0.5, 0.3]
expect:
  final_error_below: 5.0e-3   # [rad] e(2.5 s) ~ 0.58 exp(-8 x 2.5) in theory; realtime sampling
