# Koditschek (1987), secs. 4.1-4.2: a task encoded as an objective, which the gradient law of
# sec. 4.2.2 (eqs. 21-22, tau = k(q) - K2 q' - D eps~^T) lets the arm's own dynamics descend. The
# 2-link arm's tool (shoulder at (0, 0, 0.6) m, reach 0.52 m) starts 0.15 m out along +y; the goal
# is 0.42 m out, behind two spheres of 5 cm that leave a 2 cm gap on the straight way.
#  - t = 0: eq. 19 (10 J/m^2) plus the inverse-square potential of sec. 4.1.1 on the two spheres
#    (2e-3 J m^2 each, on the tool point): their pushes add up in front of the gap, so the summed
#    objective has a spurious minimum there; the arm comes to rest in it and the controller
#    publishes a stall event classified as a local minimum (sec. 4.2.2's stall point);
#  - t = 5 s: a Rimon-Koditschek navigation function of the same sphere world (plus a sphere
#    round the shoulder, which covers the folded singularity), kappa = 8 (what
#    check_navigation() finds sufficient for this world): no spurious minimum, and the arm
#    reaches the goal. The law blends the new gradient in over 0.2 s (no torque step).
# Plant: the rigid arm of eq. 15 (no motor layer, no friction), as the theorems assume.
name: gradient_stall_navigation_2link
description: "2-link arm, gradient law: a summed objective stalls at a local minimum, a navigation function reaches the goal"
cites: "Koditschek (1987), secs. 4.1.1 and 4.2.2 (eqs. 21-22), stall points; Rimon-Koditschek navigation functions"
robot: planar_2link
clock: lockstep
duration: 8.0
initial_q: [0.2928, 2.5559]      # [rad] the tool at 0.15 m out along +y
plant:
  motors: false
  friction: false
controller:
  law: gradient
  gains: {kd: 0.5}               # K2 [N m s/rad]
  stall: {dwell: 0.2}            # [s]; the other thresholds as documented (armctl laws gradient)
events:
  - at: 0.0
    objective:
      goal: {position: [0.0, 0.42, 0.6]}
      obstacles:
        - {id: 1, sphere: {radius: 0.05}, position: [0.0, 0.30, 0.66]}
        - {id: 2, sphere: {radius: 0.05}, position: [0.0, 0.30, 0.54]}
      terms:
        - {kind: endpoint, weight: 10}
        - {kind: newton, weight: 2.0e-3, obstacle: 1, points: tool}
        - {kind: newton, weight: 2.0e-3, obstacle: 2, points: tool}
  - at: 5.0
    objective:
      goal: {position: [0.0, 0.42, 0.6]}
      obstacles:
        - {id: 1, sphere: {radius: 0.05}, position: [0.0, 0.30, 0.66]}
        - {id: 2, sphere: {radius: 0.05}, position: [0.0, 0.30, 0.54]}
        - {id: 3, sphere: {radius: 0.05}, position: [0.0, 0.0, 0.6]}
      terms:
        - {kind: navigation, weight: 10, kappa: 8, workspace_radius: 0.5, workspace_center: [0.0, 0.0, 0.6]}
expect:
  stalls: [local_minimum]
  final_goal_error_below: 0.01     # [m] the stall detector's goal tolerance
  lyapunov_non_increasing: {from: 5.25, tolerance: 1.0e-6}   # V = eps~ + 1/2 q'^T M q' after the blend
  max_refusals: 0
  swaps: []
  certificate: {violations_max: 0}   # the stall is no violation: V stops falling, it does not rise
