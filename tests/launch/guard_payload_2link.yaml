# The certificate guard (controller.guard, controller/README.md). Computed torque (eq. 32 with
# h = I, sec. 5.2.1) holds the 2-link arm at a set point with the robot file's model, while the
# plant's arm carries 1 kg at the tool (0.26 m down link 2) that nobody announces: the test
# tests/launch/guard_payload_scenario_memq_test.cpp gives the plant node the robot with that point
# mass on link 2 (model::with_point_mass) and the controller the robot file. A payload event here
# would be announced on PLANT_PAYLOAD and withdraw the certificate (no certificate, not violated),
# so there is none. The law's hypotheses look intact, but the motion contradicts its certificate:
# V rises while the arm starts to sag, so LYAPUNOV says CERT_VIOLATED (3 ms in). Unguarded,
# computed torque swings down and comes to rest sagged (its stiffness at the elbow is
# M-hat_22 Kp_2 = 0.66 N m/rad against the payload's 2.5 N m), where the rest rule keeps every
# report CERT_VIOLATED (Theorem 3: the only rest is q_d). Guarded: after 10 consecutive violated
# reports (12 ms in) the controller swaps to PD plus gravity
# (Theorem 3, eq. 20) holding the position of that state, CONTROLLER_STATUS says why, and the
# guard does not swap back. The held arm still carries the payload its gravity model lacks, so it
# rests K1^-1 (k - k-hat) away from the held q (0.064 rad at most, measured).
# Plant: the rigid arm of eq. 15 (no motor layer, no friction).
name: guard_payload_2link
description: "2-link arm, computed torque at a set point: an unannounced 1 kg payload (the test gives it to the plant) sags the arm to a rest that violates its certificate; the guard swaps to PD + gravity and holds the arm"
cites: "Koditschek (1987), sec. 5.2.1, eq. 32; sec. 4.2.1, Theorem 3, eq. 20"
robot: planar_2link
clock: lockstep
duration: 2.5
initial_q: [0.3, 0.5]
plant:
  motors: false
  friction: false
controller:
  law: computed_torque
  gains: {kp: [100, 100], kd: [20, 20]}   # [1/s^2], [1/s]: w_n = 10 rad/s, zeta = 1
  set_point: [0.3, 0.5]
  guard:
    law: pd_gravity
    # K1 [N m/rad], K2 [N m s/rad] about M_ii w^2 and 2 zeta M_ii w with the payload on (M_11 ~
    # 0.6, M_22 ~ 0.074 kg m^2) for w ~ 20 rad/s, zeta ~ 0.7..0.9: the held arm settles within
    # a few tenths of a second, and the payload's 5.1 / 2.5 N m of unmodelled gravity at most
    # move it K1^-1 dk = 0.02 / 0.09 rad; the largest torque stays well below the 150 / 15 N m
    # limits of the motors.
    gains: {kp: [300, 30], kd: [25, 2]}
    violations: 10                        # [reports] 10 ms at one report per 1 ms cycle
expect:
  final_speed_below: 1.0e-2   # [rad/s] held at rest (1.6e-6 measured)
  peak_torque_below: 15.0     # [N m] no torque limit reached (the elbow's is 15 N m; 7.1 measured)
  swaps: [{law: pd_gravity}]  # the guard's, at a time the run decides
  max_refusals: 0
