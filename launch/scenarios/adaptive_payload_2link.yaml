# Adaptation watched on the bus. The Slotine-Li law (1987, after Koditschek (1987), sec. 5.3)
# holds the 2-link arm at a set point with the right model (its estimate starts at the robot file's
# parameters, and nothing moves). At t = 2 s the plant gets a payload at runtime: 1 kg at the tool,
# 0.26 m down link 2 (half again link 2's 2.05 kg), which the controller's model does not have.
# On <prefix>/PARAMETER_ESTIMATE (the truth is the robot file's model plus the payload the plant
# announces on PLANT_PAYLOAD) the error |p-hat - p| jumps from 0 to the payload's share of the ten
# parameters of link 2 (1.038); the arm sags, the estimate swings while s and p~ exchange energy
# (V = 1/2 s^T M s + 1/2 p~^T Gamma^-1 p~ does not rise), and settles where the gravity torque at
# this posture is right again: the arm is back at the set point, and the error norm is down to
# the part a single posture at rest cannot identify (link 2's inertias, and the split of its
# first moment between y and z). With gamma: 0 the arm stays sagged and the error at 1.038.
# Plant: the rigid arm of eq. 15 (no motor layer, no friction), as the law's proof assumes.
name: adaptive_payload_2link
description: "2-link arm, slotine_li at a set point: 1 kg payload at t = 2 s; the parameter error on PARAMETER_ESTIMATE jumps and falls, the arm returns to the set point"
cites: "Koditschek (1987), sec. 5.3 (linearity in the parameters); Slotine & Li (1987)"
robot: planar_2link
clock: lockstep
duration: 6.0
initial_q: [0.3, 0.5]
plant:
  motors: false
  friction: false
controller:
  law: slotine_li
  gains: {lambda: [5, 5], kd: [3, 1], gamma: 5}
  status_period: 0.05             # [s] also the PARAMETER_ESTIMATE rate
  set_point: [0.3, 0.5]
events:
  - {at: 2.0, payload: {mass: 1.0, com: [0.0, 0.0, -0.26]}}   # the plant's, not the controller's
expect:
  final_error_below: 1.0e-4       # [rad] back at the set point (2.3e-6 measured; 0.253 with gamma: 0)
  parameter_error_falls: {after: 2.0, factor: 0.2}   # last error norm <= 0.2 x its peak after the payload (0.097 measured; 1.0 with gamma: 0)
  max_refusals: 0
  # Slotine & Li's V (1/2 s^T M s + 1/2 p~^T Gamma^-1 p~) with p~ measured against the arm that
  # exists: the robot file plus the payload the plant announces (the law follows PLANT_PAYLOAD).
  # The payload at t = 2 s changes the truth, so V jumps there and the monitor starts afresh;
  # after it V never rises: 6000 certified reports, none violated.
  certificate: {violations_max: 0}
