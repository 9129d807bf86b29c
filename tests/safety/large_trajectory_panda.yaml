# The arm of the large-message test
# (tests/safety/large_trajectory_resend_under_datagram_loss_test.sh): the Panda under computed
# torque (eq. 32, w_n = 10 rad/s, zeta = 1) in realtime, separate processes, and arm-planner with
# knots every 0.1 ms, so that a plan of the base joint between q1 = -0.55 and +0.55 rad (1.1 rad,
# a triangle at 1 rad/s^2: 2 sqrt(1.1) = 2.10 s) is ~21,000 knots, 3.8 MB, 58 LCM datagrams. The
# planner re-sends the trajectory in force every 0.1 s.
name: large_trajectory_panda
description: "Panda, computed torque in realtime; arm-planner publishes ~21,000-knot trajectories"
cites: "Koditschek (1987), sec. 5.2.1, eq. 32 (h = I)"
robot: panda
clock: realtime
duration: 60.0
initial_q: [-0.55, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
plant:
  motors: false
  friction: false
controller:
  law: computed_torque
  gains: {kp: 100, kd: 20}          # [1/s^2], [1/s]
  set_point: [-0.55, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
planner:
  tracking_law: computed_torque
  tracking_gains: {kp: 100, kd: 20}
  acceleration_limit: 1.0           # [rad/s^2] slow moves: long trajectories
  knot_interval: 1.0e-4             # [s] 10 kHz knots (the profile is the same at any spacing)
  resend_period: 0.1                # [s] of state time
