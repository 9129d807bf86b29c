# The open question of Koditschek (1987), sec. 4.2.2, answered: when a task-encoding law stalls, a
# higher planning level takes over. The Panda's tool starts on one side of a wall (a box 0.4 m wide,
# 0.6 m high, 4 cm thick, standing on the floor in front of the arm); its goal is the mirror point
# on the other side. At t = 0 the planner is given the task: eq. 19 (20 J/m^2) plus Khatib's FIRAS
# potential of the wall on the tool point (influence 0.3 m). The gradient law (eqs. 21-22) lets the
# arm descend it: the tool comes to rest in front of the wall, where the pull of the goal and the
# push of the wall cancel (a true local minimum of the summed objective: the goal's pull keeps
# the tool centred on the wall), and the controller reports the stall. The planner's
# supervisor then
#   1. plans from the stalled configuration to the goal with OMPL (RRTConnect; inverse
#      kinematics for the task goal, the wall and the arm's own link shapes checked by Bullet),
#   2. publishes the time-parameterized path and selects computed torque (eq. 32, h = I),
#   3. hands back to the gradient law when the tool is within 2 cm of the goal; the gradient
#      law finishes on the objective itself (no wall within its influence there).
# Each decision is a supervisor_event_t on panda/SUPERVISOR with its reason, and each hand-over
# a hot-swap the commands show.
# Plant: the rigid arm of eq. 15 (no motor layer, no friction), as the flagship.
name: supervisor_wall_panda
description: "Panda: the gradient law stalls in front of a wall; the supervisor plans around it with OMPL, tracks with computed torque, hands back at the goal"
cites: "Koditschek (1987), sec. 4.2.2 (eqs. 21-22, stall points), eq. 32 (h = I)"
robot: panda
clock: lockstep
duration: 12.0
initial_q: [-0.68, 0.55, 0.0, -1.45, 0.0, 2.0, 0.785]   # [rad] the tool at (0.55, -0.45, 0.37) m
plant:
  motors: false
  friction: false
  fallback: {kp: 50.0, kd: 10.0}
controller:
  law: gradient
  gains: {kd: [8, 8, 6, 6, 2, 2, 1]}   # K2 [N m s/rad], a diagonal
  stall: {dwell: 0.3}                  # [s]; the other thresholds as documented
planner:
  law: gradient
  gains: {kd: [8, 8, 6, 6, 2, 2, 1]}
  tracking_law: computed_torque
  tracking_gains: {kp: 100, kd: 20}    # [1/s^2], [1/s]: w_n = 10 rad/s, zeta = 1
  supervisor:
    planner: RRTConnect
    time_limit: 2.0                    # [s] wall time per plan
    handback_distance: 0.02            # [m]
events:
  - at: 0.0
    task:
      goal: {position: [0.55, 0.40, 0.37]}
      obstacles:
        - {id: 1, name: wall, box: {size: [0.4, 0.04, 0.6]}, position: [0.6, 0.0, 0.3]}
      terms:
        - {kind: endpoint, weight: 20}
        - {kind: firas, weight: 0.35, obstacle: 1, influence: 0.35, points: tool}
expect:
  stalls: [local_minimum]
  supervisor: [task, stall_planned, near_goal]
  swaps: [{law: computed_torque}, {law: gradient}]
  final_goal_error_below: 0.005        # [m]
  max_refusals: 0
  # Both laws keep their certificates. computed_torque (eq. 32: V' = -e'^T Kd e') tracks the
  # planned trapezoidal profile (|q_r''| to 8.5 rad/s^2) with |e| up to 8.2e-4 rad: the plant's
  # q' is the mean velocity over its last 1 ms step, half a step behind q, so along the states
  # d/dt e = e' + (dt/2) q'' (measured: 4.24e-3 rad/s = 0.5 ms x 8.49 rad/s^2), and V rises by
  # Kp e . (dt/2) q'' where the continuous V' falls. The check allows that half-step term
  # (controller/include/arm/controller/lyapunov_monitor.hpp); without it 1782 of 2704 reports
  # were CERT_VIOLATED, for any plant.dt (e and V' scale with dt alike).
  certificate:
    gradient: {violations_max: 0}
    computed_torque: {violations_max: 0}
