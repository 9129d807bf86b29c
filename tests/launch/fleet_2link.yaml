# The arm of the fleet tests (tests/launch/fleet_memq_test.cpp): the two-link vertical arm of the
# fault tests (tests/safety/safety_2link.yaml: PD plus gravity cancellation, Koditschek (1987),
# sec. 4.2.1, Theorem 3, eq. 20, gains for w ~ 9 rad/s and zeta ~ 0.9), in lockstep. Each arm of a
# fleet gets its own set point from the test; the file's is arm 0's default.
name: fleet_2link
description: "2-link arm, PD + gravity (Theorem 3) in lockstep: one arm of a fleet"
cites: "Koditschek (1987), sec. 4.2.1, Theorem 3, eq. 20"
robot: planar_2link
clock: lockstep
duration: 5.0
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
