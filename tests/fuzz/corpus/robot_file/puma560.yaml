# puma560: Unimation PUMA 560, 6-DOF geared industrial arm (DC servo motors, gear trains), the
# classic arm of the 1980s control literature.
# Sources:
#  [1] B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and inertial parameters of
#      the PUMA 560 arm", Proc. IEEE ICRA 1986, pp. 510-518 (link inertial parameters; Table 7
#      maximum joint torques, used here as quoted by a secondary source, original not checked).
#  [2] P. I. Corke, Robotics Toolbox for Python, roboticstoolbox/models/DH/Puma560.py (standard DH,
#      SI units; per-joint Jm, G, B, Tc); identical actuator data in Robotics Toolbox for MATLAB,
#      models/mdl_puma560.m. Both cite [3].
#  [3] P. I. Corke, B. Armstrong-Helouvry, "A search for consensus among model parameters reported
#      for the PUMA 560 robot", Proc. IEEE ICRA 1994, San Diego, pp. 1608-1613.
#  [4] P. I. Corke, "Visual Control of Robots: High-Performance Visual Servoing", Research Studies
#      Press, 1996, Table 2.18 (motor-referenced voltage-saturation speeds 120, 163, 129, 406, 366,
#      440 rad/s) and Table 2.21 (load-referenced speeds). Taken as quoted by a third-party code base
#      that cites these tables; NOT checked against the book here.
#  [5] P. I. Corke, "Robotics, Vision and Control", 3rd ed. (Python), Springer 2023, Sec. 9.1, and its
#      companion code RVC3/models/vloop.py: joint-2 motor Km = 0.228 N m/A, motor torque limit 0.9 N m.
# Kinematics/inertia: puma560.urdf, generated from puma560_dh.yaml (see there for per-parameter notes).
#
# Conventions used below (for the model library):
#  * gear_ratio N = motor angle / joint angle, given as a MAGNITUDE. [2] prints G1 = -62.6111 and
#    G3 = -53.7063: the minus sign only says that motor and joint turn in opposite directions; it
#    changes no torque, inertia or friction magnitude. Motor-side values are scaled to the joint by
#    N (torques, Coulomb friction) and N^2 (inertia, viscous friction), exactly as [2] does
#    (Link.friction uses |G|).
#  * [2] gives friction at the MOTOR; below it is converted to the JOINT side: viscous = B*N^2,
#    coulomb = Tc*N. [2]'s Tc = [Tc+, Tc-] is asymmetric and is selected by the sign of the JOINT
#    velocity (toolbox documentation), so coulomb_positive/negative below are the friction torque
#    MAGNITUDES (N m, >= 0) opposing motion when the joint velocity is positive/negative.
#  * motor electrical constants (K_tau of joints 1 and 3..6, R_a, L_a), transmission stiffness and
#    damping, stiction and Stribeck velocity and the supply voltage are ASSUMED: no published figure
#    was found in the material available to this project. The reasoning is given per line.
name: puma560
description: "Unimation PUMA 560, 6-DOF, geared DC-servo arm; Armstrong-Khatib-Burdick 1986 inertias via Corke's standard-DH table"
model:
  urdf: puma560.urdf            # path relative to this YAML file (generated from puma560_dh.yaml)
  end_effector: tool            # URDF link = DH frame 6 at the wrist centre (no flange offset)
gravity: [0.0, 0.0, -9.81]      # [m/s^2] base frame z up (DH frame 0 on the mounting surface); assumed standard value
actuators:
  - joint: joint1
    gear_ratio: 62.6111             # [-] [2] G1 = -62.6111 (sign = direction only, see header)
    motor:
      torque_constant: 0.228        # [N m/A] assumed: joints 1-3 use the same motor type in [2] (same Jm = 200e-6), so the joint-2 value of [5] is used
      back_emf_constant: 0.228      # [V s/rad] = K_tau in SI units (power balance of an ideal DC machine), not separately measured
      armature_resistance: 2.1      # [ohm] assumed: typical of ~150-200 W permanent-magnet DC servomotors with K_tau ~ 0.2 N m/A
      armature_inductance: 3.0e-3   # [H] assumed: iron-core brush DC servo of this size; L/R ~ 1.4 ms
      rotor_inertia: 2.0e-4         # [kg m^2] [2] Jm (motor side)
    transmission:
      stiffness: 1.0e+4             # [N m/rad] assumed: ~0.01 rad wind-up at the 97.6 N m maximum torque; puts the two-inertia mode near 20 Hz at q = 0
      damping: 7.9                  # [N m s/rad] assumed: damping ratio 0.05 of that mode (J_link 3.18, N^2 Jm 0.784 kg m^2 at q = 0)
    friction:
      viscous: 5.80                 # [N m s/rad] [2] B = 1.48e-3 (motor) x N^2
      coulomb_positive: 24.73       # [N m] [2] Tc+ = 0.395 (motor) x N
      coulomb_negative: 27.24       # [N m] [2] Tc- = -0.435 (motor) x N, magnitude
      stiction: 32.7                # [N m] assumed: 1.2 x the larger Coulomb level (static friction of geared joints exceeds Coulomb by tens of percent)
      stribeck_velocity: 0.01       # [rad/s] assumed: joint-side Stribeck velocity of order 1e-2 rad/s for lubricated gear trains
    limits:
      voltage: 40.0                 # [V] assumed: with K_b = 0.228 gives a 175 rad/s no-load motor speed, of the order of the 120-163 rad/s voltage-saturation speeds of joints 1-3 in [4] Table 2.18
      current: 6.84                 # [A] derived: torque limit / (N K_tau) = 97.6 / (62.6111 x 0.228), so the torque limit is reachable ([5] uses a lower 0.9 N m motor torque limit for joint 2)
      torque: 97.6                  # [N m] [1] Table 7 maximum torque, as quoted (see [1] note)
  - joint: joint2
    gear_ratio: 107.815             # [-] [2] G2
    motor:
      torque_constant: 0.228        # [N m/A] [5] Sec. 9.1 / RVC3/models/vloop.py, joint-2 motor
      back_emf_constant: 0.228      # [V s/rad] = K_tau in SI units (power balance), not separately measured
      armature_resistance: 2.1      # [ohm] assumed: as joint 1 (same motor type)
      armature_inductance: 3.0e-3   # [H] assumed: as joint 1
      rotor_inertia: 2.0e-4         # [kg m^2] [2] Jm
    transmission:
      stiffness: 2.0e+4             # [N m/rad] assumed: ~0.01 rad wind-up at 186.4 N m; two-inertia mode near 21 Hz at q = 0
      damping: 15.0                 # [N m s/rad] assumed: damping ratio 0.05 (J_link 2.13, N^2 Jm 2.32 kg m^2 at q = 0)
    friction:
      viscous: 9.50                 # [N m s/rad] [2] B = 0.817e-3 (motor) x N^2
      coulomb_positive: 13.58       # [N m] [2] Tc+ = 0.126 (motor) x N
      coulomb_negative: 7.65        # [N m] [2] Tc- = -0.071 (motor) x N, magnitude
      stiction: 16.3                # [N m] assumed: 1.2 x the larger Coulomb level
      stribeck_velocity: 0.01       # [rad/s] assumed: as joint 1
    limits:
      voltage: 40.0                 # [V] assumed: as joint 1 (no-load 175 rad/s vs 163 rad/s in [4] Table 2.18)
      current: 7.58                 # [A] derived: 186.4 / (107.815 x 0.228)
      torque: 186.4                 # [N m] [1] Table 7, as quoted
  - joint: joint3
    gear_ratio: 53.7063             # [-] [2] G3 = -53.7063 (sign = direction only)
    motor:
      torque_constant: 0.228        # [N m/A] assumed: same motor type as joint 2 (same Jm in [2])
      back_emf_constant: 0.228      # [V s/rad] = K_tau in SI units (power balance)
      armature_resistance: 2.1      # [ohm] assumed: as joint 1
      armature_inductance: 3.0e-3   # [H] assumed: as joint 1
      rotor_inertia: 2.0e-4         # [kg m^2] [2] Jm
    transmission:
      stiffness: 1.0e+4             # [N m/rad] assumed: ~0.01 rad wind-up at 89.4 N m; two-inertia mode near 34 Hz at q = 0
      damping: 4.7                  # [N m s/rad] assumed: damping ratio 0.05 (J_link 0.362, N^2 Jm 0.577 kg m^2 at q = 0)
    friction:
      viscous: 3.98                 # [N m s/rad] [2] B = 1.38e-3 (motor) x N^2
      coulomb_positive: 7.09        # [N m] [2] Tc+ = 0.132 (motor) x N
      coulomb_negative: 5.64        # [N m] [2] Tc- = -0.105 (motor) x N, magnitude
      stiction: 8.5                 # [N m] assumed: 1.2 x the larger Coulomb level
      stribeck_velocity: 0.01       # [rad/s] assumed: as joint 1
    limits:
      voltage: 40.0                 # [V] assumed: as joint 1 (no-load 175 rad/s vs 129 rad/s in [4] Table 2.18)
      current: 7.30                 # [A] derived: 89.4 / (53.7063 x 0.228)
      torque: 89.4                  # [N m] [1] Table 7, as quoted
  - joint: joint4
    gear_ratio: 76.0364             # [-] [2] G4
    motor:
      torque_constant: 0.09         # [N m/A] assumed: smaller wrist motor (Jm 33e-6 in [2]); with the assumed 40 V it gives a 444 rad/s no-load speed, just above the 366-440 rad/s wrist voltage-saturation speeds of [4] Table 2.18
      back_emf_constant: 0.09       # [V s/rad] = K_tau in SI units (power balance)
      armature_resistance: 4.0      # [ohm] assumed: typical of ~50 W permanent-magnet DC servomotors
      armature_inductance: 2.0e-3   # [H] assumed: L/R ~ 0.5 ms
      rotor_inertia: 3.3e-5         # [kg m^2] [2] Jm
    transmission:
      stiffness: 2.5e+3             # [N m/rad] assumed: ~0.01 rad wind-up at 24.2 N m (wrist drives use long shafts and gears)
      damping: 0.20                 # [N m s/rad] assumed: damping ratio 0.05 of the two-inertia mode at q = 0 (J_link 1.6e-3, N^2 Jm 0.191 kg m^2)
    friction:
      viscous: 0.412                # [N m s/rad] [2] B = 71.2e-6 (motor) x N^2
      coulomb_positive: 0.852       # [N m] [2] Tc+ = 11.2e-3 (motor) x N
      coulomb_negative: 1.285       # [N m] [2] Tc- = -16.9e-3 (motor) x N, magnitude
      stiction: 1.54                # [N m] assumed: 1.2 x the larger Coulomb level
      stribeck_velocity: 0.01       # [rad/s] assumed: as joint 1
    limits:
      voltage: 40.0                 # [V] assumed: same supply as joints 1-3
      current: 3.54                 # [A] derived: 24.2 / (76.0364 x 0.09)
      torque: 24.2                  # [N m] [1] Table 7, as quoted
  - joint: joint5
    gear_ratio: 71.923              # [-] [2] G5
    motor:
      torque_constant: 0.09         # [N m/A] assumed: as joint 4 (same Jm in [2])
      back_emf_constant: 0.09       # [V s/rad] = K_tau in SI units (power balance)
      armature_resistance: 4.0      # [ohm] assumed: as joint 4
      armature_inductance: 2.0e-3   # [H] assumed: as joint 4
      rotor_inertia: 3.3e-5         # [kg m^2] [2] Jm
    transmission:
      stiffness: 2.0e+3             # [N m/rad] assumed: ~0.01 rad wind-up at 20.1 N m
      damping: 0.11                 # [N m s/rad] assumed: damping ratio 0.05 at q = 0 (J_link 6.4e-4, N^2 Jm 0.171 kg m^2)
    friction:
      viscous: 0.427                # [N m s/rad] [2] B = 82.6e-6 (motor) x N^2
      coulomb_positive: 0.666       # [N m] [2] Tc+ = 9.26e-3 (motor) x N
      coulomb_negative: 1.043       # [N m] [2] Tc- = -14.5e-3 (motor) x N, magnitude
      stiction: 1.25                # [N m] assumed: 1.2 x the larger Coulomb level
      stribeck_velocity: 0.01       # [rad/s] assumed: as joint 1
    limits:
      voltage: 40.0                 # [V] assumed: same supply as joints 1-3
      current: 3.11                 # [A] derived: 20.1 / (71.923 x 0.09)
      torque: 20.1                  # [N m] [1] Table 7, as quoted
  - joint: joint6
    gear_ratio: 76.686              # [-] [2] G6
    motor:
      torque_constant: 0.09         # [N m/A] assumed: as joint 4 (same Jm in [2])
      back_emf_constant: 0.09       # [V s/rad] = K_tau in SI units (power balance)
      armature_resistance: 4.0      # [ohm] assumed: as joint 4
      armature_inductance: 2.0e-3   # [H] assumed: as joint 4
      rotor_inertia: 3.3e-5         # [kg m^2] [2] Jm
    transmission:
      stiffness: 2.0e+3             # [N m/rad] assumed: ~0.01 rad wind-up at 21.3 N m (mode ~1 kHz with the bare flange: stiff ODE)
      damping: 0.028                # [N m s/rad] assumed: damping ratio 0.05 at q = 0 (J_link 4e-5, N^2 Jm 0.194 kg m^2)
    friction:
      viscous: 0.216                # [N m s/rad] [2] B = 36.7e-6 (motor) x N^2
      coulomb_positive: 0.304       # [N m] [2] Tc+ = 3.96e-3 (motor) x N
      coulomb_negative: 0.805       # [N m] [2] Tc- = -10.5e-3 (motor) x N, magnitude
      stiction: 0.97                # [N m] assumed: 1.2 x the larger Coulomb level
      stribeck_velocity: 0.01       # [rad/s] assumed: as joint 1
    limits:
      voltage: 40.0                 # [V] assumed: same supply as joints 1-3
      current: 3.09                 # [A] derived: 21.3 / (76.686 x 0.09)
      torque: 21.3                  # [N m] [1] Table 7, as quoted
