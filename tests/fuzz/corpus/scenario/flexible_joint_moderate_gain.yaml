# Koditschek (1987), sec. 2.2.3 (and sec. 3.2.2, eq. 18): the Panda with its (assumed) DC motors,
# armature inductance and flexible transmissions, i.e. dynamics of higher order than the rigid model
# the PD + gravity law of eq. 20 is designed on. At moderate gains the law still brings the arm to
# its set point. flexible_joint_high_gain is the same run with the gains 20 times higher. Friction
# off, so that the difference is the gains alone; 5 sub-steps resolve the ~33 Hz transmission mode.
name: flexible_joint_moderate_gain
description: "Panda with motors and flexible joints, pd_gravity at moderate gains: converges"
cites: "Koditschek (1987), sec. 2.2.3 (with sec. 3.2.2, eq. 18)"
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
    kp: [100, 100, 100, 100, 10, 10, 10]
    kd: [20, 20, 20, 20, 2, 2, 2]
  set_point: [0.2, -0.6, 0.1, -2.2, 0.1, 1.7, 0.9]
expect:
  final_error_below: 1.0e-3          # [rad]
  peak_torque_below: 87.0            # [N m]
  max_refusals: 0
  # The certificate of eq. 20 is the rigid model's: V = 1/2 e^T K1 e + 1/2 q'^T M q' of the links
  # alone. With flexible transmissions (eq. 18) the springs trade energy with the links at the
  # ~33 Hz mode, so V rises for a few steps at a time although the arm converges: the
  # higher-order dynamics of sec. 2.2.3 that the rigid certificate knows nothing of. Measured:
  # the first violation at t = 0.003 s (V' = 2.57 against -0.157 predicted), 864 of 3001 reports
  # violated, in bursts of at most 16 (0.015 s), spread over the whole approach.
  certificate: {expect_violation: {after: 0.0, before: 0.1}}
