# pendulum_1dof: the 1-DOF "simple pendulum" of Koditschek 1987 sec. 2.1, moving in a horizontal
# plane (joint axis vertical, no gravity torque): M th'' = tau, one rigid link on a direct-drive DC
# servo. Koditschek (1987) gives no numbers; the hardware chosen is the Quanser Qube-Servo 3 (direct-drive
# brushed DC motor, rotary arm of its rotary-pendulum module with the pendulum link removed).
# Sources:
#  [1] Quanser Inc., "Qube-Servo 3 User Manual", sec. 2.4 "System Parameters", Table 2.2
#      "Qube-Servo 3 System Parameters" (motor, hub, rotary arm and amplifier data).
#  [2] D. E. Koditschek, "Lyapunov Analysis of Robot Motion", tutorial notes, IEEE Int. Conf.
#      Robotics and Automation, 1987, sec. 2.1 (model) and sec. 3.2 (motor eq. 17, transmission eq. 18).
# Link mass distribution, transmission, friction and position limits are ASSUMED (reasons per line).
name: pendulum_1dof
description: "1-DOF horizontal arm (M th'' = tau): Quanser Qube-Servo 3 direct-drive motor and rotary arm"
model:
  urdf: pendulum_1dof.urdf      # path relative to this YAML file
  end_effector: tool            # URDF link at the tip of the arm
gravity: [0.0, 0.0, -9.81]      # [m/s^2] base frame z up, along the joint axis: no torque on the link; assumed standard value
actuators:
  - joint: joint1
    gear_ratio: 1.0                 # [-] [1] direct drive (the arm attaches to the hub on the motor shaft)
    motor:
      torque_constant: 0.0422       # [N m/A] [1] Table 2.2 k_t
      back_emf_constant: 0.0422     # [V s/rad] [1] Table 2.2 k_m
      armature_resistance: 7.5      # [ohm] [1] Table 2.2 R_m (terminal resistance)
      armature_inductance: 1.15e-3  # [H] [1] Table 2.2 L_m
      rotor_inertia: 2.0e-6         # [kg m^2] [1] Table 2.2: rotor J_m = 1.4e-6 plus attachment hub J_h = 0.6e-6 (the hub is rigid on the shaft)
    transmission:
      stiffness: 20.0               # [N m/rad] assumed: compliance of the magnetic arm-to-hub coupling and shaft; puts the rotor-against-arm mode near 500 Hz, far above any control bandwidth (a direct drive is close to rigid)
      damping: 6.3e-4               # [N m s/rad] assumed: damping ratio 0.05 of that mode (arm 2.29e-4, rotor+hub 2.0e-6 kg m^2)
    friction:
      viscous: 5.0e-6               # [N m s/rad] assumed: bearing/brush viscous loss of a small coreless DC motor (order 1e-6..1e-5); [1] gives none
      coulomb: 3.0e-3               # [N m] assumed: ~0.8 x the stiction below
      stiction: 3.7e-3              # [N m] assumed: torque at the amplifier's 0.65 V default deadband of [1] Table 2.2, k_t x 0.65 V / R_m = 3.66e-3 N m, taken as the order of the breakaway torque
      stribeck_velocity: 0.1        # [rad/s] assumed: small brushed-motor Stribeck region of order 0.1 rad/s
    limits:
      voltage: 10.0                 # [V] [1] Table 2.2 amplifier output voltage range (recommended) +-10 V (maximum +-15 V)
      current: 1.8                  # [A] [1] Table 2.2 amplifier peak stall current (1.8 A @ 15 V; continuous 0.58 A)
      torque: 0.07596               # [N m] derived: k_t x peak current = 0.0422 x 1.8 (at 10 V the stall torque is k_t V / R_m = 0.056 N m)
