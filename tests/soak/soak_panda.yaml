# The arm of the soak test (tests/soak/soak.sh, README "Soak test"): the Panda under computed
# torque (Koditschek (1987), sec. 5.2.1, eq. 32 with h = I) at 1 kHz in realtime, plant and
# controller as separate processes. The soak script overrides the duration (10 min by default) and,
# every --swap-every seconds, moves the set point and swaps the law (computed_torque <-> pd_gravity,
# eq. 20) over the bus with armctl, so the run exercises law construction and swaps as well as the 1
# kHz loop. Plant: the rigid arm (no motors, no friction), as in computed_torque_panda.yaml.
name: soak_panda
description: "Panda, computed torque at 1 kHz realtime: the arm of the soak test"
cites: "Koditschek (1987), sec. 5.2.1, eq. 32 (h = I); sec. 4.2.1, eq. 20"
robot: panda
clock: realtime
duration: 600.0
initial_q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
plant:
  motors: false
  friction: false
  fallback: {kp: 50.0, kd: 10.0}       # [N m/rad], [N m s/rad] as in hotswap_panda.yaml
controller:
  law: computed_torque
  gains: {kp: 100, kd: 20}               # [1/s^2], [1/s]: w_n = 10 rad/s, zeta = 1
  set_point: [0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.9]
expect:
  max_refusals: 0
