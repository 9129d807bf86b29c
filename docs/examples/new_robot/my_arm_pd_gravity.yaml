# The example of docs/new-robot.md: my_arm (a bare URDF, so its actuator data are ASSUMED) brought
# from hanging straight down to q = (0.5, 0.5) rad by PD plus gravity cancellation, Koditschek
# (1987), sec. 4.2.1, Theorem 3 (eq. 20). Gains from arm-model's M(q) at the set point
# (`arm-model my_arm.urdf --q 0.5,0.5`: M11 = 0.136, M22 = 0.0126 kg m^2): kp_i = M_ii w_i^2 and
# kd_i = 2 M_ii w_i (damping ratio about 1) for w = 12.1 and 17.8 rad/s. The largest torque, about
# kp1 x 0.5 rad + k1(q) <= 10 + 2.2 N m, stays below the 30 N m effort limit.
name: my_arm_pd_gravity
description: "my_arm (bare URDF, ASSUMED actuators), PD + gravity (Theorem 3) to a set point"
cites: "Koditschek (1987), sec. 4.2.1, Theorem 3, eq. 20"
robot: my_arm.urdf                   # a bare URDF, next to this file
clock: lockstep
duration: 2.0
initial_q: [0.0, 0.0]
plant:
  friction: false                    # (a bare URDF has none; the motor layer is off by default)
controller:
  law: pd_gravity
  gains:
    kp: [20.0, 4.0]                  # [N m/rad]
    kd: [3.4, 0.45]                  # [N m s/rad]
  set_point: [0.5, 0.5]              # [rad]
expect:
  final_error_below: 1.0e-3          # [rad] the critically damped error is far below this by 2 s (w t = 24 for the shoulder)
  final_speed_below: 1.0e-2          # [rad/s]
  max_refusals: 0
  swaps: []
  certificate: {violations_max: 0}
