# The arm of the guard's delay test (guard_stops_delayed_command_swing_test.sh): the fault tests'
# arm (safety_2link.yaml: the two-link vertical arm under PD plus gravity cancellation, Koditschek
# (1987) sec. 4.2.1, Theorem 3, eq. 20, at 1 kHz in realtime, separate processes; gains for
# w ~ 9 rad/s and zeta ~ 0.9) with the robot file's friction on (viscous, Coulomb and stiction,
# launch/robots/planar_2link.yaml, all assumed there), as a real arm has it. Friction does not
# keep the delayed PD plus gravity from swinging the arm to its torque limits; it damps the links'
# own pendulum modes, which a hold through 200 ms of delay cannot (link 2 swings at ~8 rad/s,
# where 0.2 s is a phase lag of 1.6 rad). The test overrides the duration.
name: guard_delay_2link
description: "2-link arm, PD + gravity (Theorem 3) in realtime, with friction: the arm of the guard delay test"
robot: planar_2link
clock: realtime
duration: 2.5
initial_q: [0.0, 0.0]
plant:
  motors: false
  friction: true
  fallback: {kp: 20.0, kd: 4.0}
controller:
  law: pd_gravity
  gains:
    kp: [30.0, 0.6]      # K1 [N m/rad]
    kd: [6.0, 0.12]      # K2 [N m s/rad]
  set_point: [0.5, 0.3]
