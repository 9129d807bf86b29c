# Koditschek (1987), sec. 2.2.3, the liabilities of high gain: "the presence of higher order
# dynamics than modeled ... will virtually guarantee that gain increases past a certain magnitude
# result in deleterious performance, and, ultimately, destabilize the closed loop system. Moreover,
# given the inevitable power constraints of the real world, there will be some upper limit on the
# magnitude of w^2, 2 zeta w which may be implemented". The run of flexible_joint_moderate_gain
# (motors, inductance, flexible transmissions of eq. 18, torque limits) with K1, K2 20 times
# higher: the torques sit at the limits and the arm does not settle within the 3 s in which the
# moderate gains reach the set point to 1e-3 rad.
name: flexible_joint_high_gain
description: "Panda with motors and flexible joints, pd_gravity at 20x gains: does not settle"
cites: "Koditschek (1987), sec. 2.2.3"
robot: panda
clock: lockstep
duration: 3.0
initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
plant:
  substeps: 5
  friction: false
  fallback: {kp: 50.0, kd: 10.0}
controller:
  law: pd_gravity
  gains:
    kp: [2000, 2000, 2000, 2000, 200, 200, 200]
    kd: [400, 400, 400, 400, 40, 40, 40]
  set_point: [0.2, -0.6, 0.1, -2.2, 0.1, 1.7, 0.9]
expect:
  final_error_above: 1.0e-2          # [rad] still away from the set point at the end
  peak_torque_above: 86.0            # [N m] the 87 N m limit is reached
  max_refusals: 0
  # The failure of sec. 2.2.3 shows as saturation, not as a violation: from the first step some
  # joint is at its torque limit, so the law withdraws its certificate (CERT_NO_CERTIFICATE,
  # "joint 0 saturated") in every report; there is nothing it claims that could be violated.
  certificate: {violations_max: 0}
