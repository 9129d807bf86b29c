# panda: Franka Emika Panda, 7-DOF lightweight collaborative arm with joint torque sensors and
# elastic (harmonic-drive) joints; arm only, no hand, tool frame at the flange.
# Sources:
#  [1] Franka Emika, FCI documentation, "Control parameters specifications": Denavit-Hartenberg
#      table (modified/Craig convention) and "Limits for Panda" (q_min/q_max, dq_max, tau_j_max);
#      repository frankaemika/docs, files source/control_parameters.rst and
#      source/control-parameters-joint-panda.csv.
#  [2] C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic Identification of the
#      Franka Emika Panda Robot With Retrieval of Feasible Parameters Using Penalty-Based
#      Optimization", IEEE Robotics and Automation Letters 4(4), 2019, pp. 4147-4154, and its
#      supplementary material (revised Oct. 15, 2019; repository marcocognetti/FrankaEmikaPandaDynModel,
#      pdf/RA-L_2019_PandaDynIdent_SUPPLEMENTARY_MATERIAL.pdf): Table I friction parameters,
#      Table III classical (linear) friction fit, Tables VIII-IX inertial parameters.
#  [3] franka_description (repository frankaemika/franka_ros, franka_description/robots/panda_arm.xacro):
#      joint origins (cross-check of the DH conversion) and self-collision capsules.
# Kinematics, inertia and collision envelopes: panda.urdf (see its header).
#
# Franka publishes NO motor, gear or transmission data. Everything under motor:, gear_ratio and
# transmission: is ASSUMED (plausible magnitudes for a harmonic-drive, brushless-motor joint of this
# torque class) and must not be read as Panda data.
#
# Friction conversion. [2] Table I models the joint friction as
#     tau_f(qd) = phi1 / (1 + exp(-phi2 (qd + phi3))) - phi1 / (1 + exp(-phi2 phi3))
# (zero at qd = 0, a smooth step, no linear term). Its limits are
#     qd -> +inf : +phi1 (1 - s0),   qd -> -inf : -phi1 s0,   with s0 = 1 / (1 + exp(-phi2 phi3)),
# so coulomb_positive = phi1 (1 - s0) and coulomb_negative = phi1 s0 (magnitudes, N m, of the
# friction opposing motion for positive / negative joint velocity); viscous = 0 because the model
# has none; stiction = the larger Coulomb level because the model has no breakaway peak; and
# stribeck_velocity = 1/phi2, the velocity scale of the sigmoid (it reaches 73 % of its swing at
# |qd + phi3| = 1/phi2), for use as a smoothing velocity. Sign convention of tau_f as in [2] (the
# torque needed to overcome friction). The alternative linear fit of [2] Table III
# (tau_f = fv qd + fc sign(qd) + fo, "pi-hat CLS" column) is quoted per joint in the comments.
name: panda
description: "Franka Emika Panda, 7-DOF torque-sensed arm; Franka DH and limits, Gaz et al. 2019 inertias and friction; actuator constants assumed"
model:
  urdf: panda.urdf              # path relative to this YAML file
  end_effector: tool            # URDF link at the flange (DH "Flange" row of [1], d = 0.107)
gravity: [0.0, 0.0, -9.81]      # [m/s^2] base frame z up; assumed standard value
actuators:
  - joint: joint1
    gear_ratio: 100.0               # [-] assumed: harmonic-drive class (typical ratios 50-160); not published by Franka
    motor:
      torque_constant: 0.10         # [N m/A] assumed: brushless servo; 87 N m / 100 = 0.87 N m at the motor -> 8.7 A
      back_emf_constant: 0.10       # [V s/rad] = K_tau in SI units (power balance), assumed like K_tau
      armature_resistance: 0.5      # [ohm] assumed: phase-to-phase resistance of a ~200 W low-voltage servomotor
      armature_inductance: 0.5e-3   # [H] assumed: L/R ~ 1 ms
      rotor_inertia: 5.0e-5         # [kg m^2] assumed: motor side; reflects to 0.5 kg m^2 at the joint
    transmission:
      stiffness: 1.0e+4            # [N m/rad] assumed: order of harmonic drive + torque-sensor stiffness in lightweight arms; franka_description [3] carries <dynamics K="7000"> per joint (a simulator setting, same order)
      damping: 4.9                  # [N m s/rad] assumed: damping ratio 0.05 of the two-inertia mode (~33 Hz) at q = (0,-pi/4,0,-3pi/4,0,pi/2,pi/4)
    friction:
      viscous: 0.0                  # [N m s/rad] [2] Table I model has no viscous term (Table III linear fit: fv = 0.0665)
      coulomb_positive: 0.2455      # [N m] [2] Table I: phi1 (1 - s0), phi1 = 0.54615, phi2 = 5.1181, phi3 = 0.039533 (Table III: fc = 0.2450, fo = -0.1073)
      coulomb_negative: 0.3006      # [N m] [2] Table I: phi1 s0
      stiction: 0.3006              # [N m] [2] Table I model has no breakaway peak: larger Coulomb level
      stribeck_velocity: 0.195      # [rad/s] [2] Table I: 1/phi2
    limits:
      voltage: 48.0                 # [V] assumed: a typical low-voltage DC bus of collaborative-arm joint drives
      current: 8.7                  # [A] derived: torque limit / (N K_tau) = 87 / (100 x 0.10)
      torque: 87.0                  # [N m] [1] tau_j_max
  - joint: joint2
    gear_ratio: 100.0               # [-] assumed: as joint 1
    motor:
      torque_constant: 0.10         # [N m/A] assumed: as joint 1
      back_emf_constant: 0.10       # [V s/rad] = K_tau in SI units, assumed
      armature_resistance: 0.5      # [ohm] assumed: as joint 1
      armature_inductance: 0.5e-3   # [H] assumed: as joint 1
      rotor_inertia: 5.0e-5         # [kg m^2] assumed: as joint 1
    transmission:
      stiffness: 1.0e+4            # [N m/rad] assumed: as joint 1
      damping: 6.1                  # [N m s/rad] assumed: damping ratio 0.05 (~26 Hz mode at the pose above)
    friction:
      viscous: 0.0                  # [N m s/rad] [2] Table I: no viscous term (Table III: fv = 0.1987)
      coulomb_positive: 0.3852      # [N m] [2] Table I: phi1 (1 - s0), phi1 = 0.87224, phi2 = 9.0657, phi3 = 0.025882 (Table III: fc = 0.1523, fo = -0.1566)
      coulomb_negative: 0.4871      # [N m] [2] Table I: phi1 s0
      stiction: 0.4871              # [N m] [2] Table I: no breakaway peak
      stribeck_velocity: 0.110      # [rad/s] [2] Table I: 1/phi2
    limits:
      voltage: 48.0                 # [V] assumed: as joint 1
      current: 8.7                  # [A] derived: 87 / (100 x 0.10)
      torque: 87.0                  # [N m] [1] tau_j_max
  - joint: joint3
    gear_ratio: 100.0               # [-] assumed: as joint 1
    motor:
      torque_constant: 0.10         # [N m/A] assumed: as joint 1
      back_emf_constant: 0.10       # [V s/rad] = K_tau in SI units, assumed
      armature_resistance: 0.5      # [ohm] assumed: as joint 1
      armature_inductance: 0.5e-3   # [H] assumed: as joint 1
      rotor_inertia: 5.0e-5         # [kg m^2] assumed: as joint 1
    transmission:
      stiffness: 1.0e+4            # [N m/rad] assumed: as joint 1
      damping: 5.6                  # [N m s/rad] assumed: damping ratio 0.05 (~28 Hz mode)
    friction:
      viscous: 0.0                  # [N m s/rad] [2] Table I: no viscous term (Table III: fv = 0.0399)
      coulomb_positive: 0.3938      # [N m] [2] Table I: phi1 (1 - s0), phi1 = 0.64068, phi2 = 10.136, phi3 = -0.04607 (Table III: fc = 0.1827, fo = -0.0686)
      coulomb_negative: 0.2469      # [N m] [2] Table I: phi1 s0
      stiction: 0.3938              # [N m] [2] Table I: no breakaway peak
      stribeck_velocity: 0.0987     # [rad/s] [2] Table I: 1/phi2
    limits:
      voltage: 48.0                 # [V] assumed: as joint 1
      current: 8.7                  # [A] derived: 87 / (100 x 0.10)
      torque: 87.0                  # [N m] [1] tau_j_max
  - joint: joint4
    gear_ratio: 100.0               # [-] assumed: as joint 1
    motor:
      torque_constant: 0.10         # [N m/A] assumed: as joint 1
      back_emf_constant: 0.10       # [V s/rad] = K_tau in SI units, assumed
      armature_resistance: 0.5      # [ohm] assumed: as joint 1
      armature_inductance: 0.5e-3   # [H] assumed: as joint 1
      rotor_inertia: 5.0e-5         # [kg m^2] assumed: as joint 1
    transmission:
      stiffness: 1.0e+4            # [N m/rad] assumed: as joint 1
      damping: 5.5                  # [N m s/rad] assumed: damping ratio 0.05 (~29 Hz mode)
    friction:
      viscous: 0.0                  # [N m s/rad] [2] Table I: no viscous term (Table III: fv = 0.2257)
      coulomb_positive: 0.5752      # [N m] [2] Table I: phi1 (1 - s0), phi1 = 1.2794, phi2 = 5.5903, phi3 = 0.036194 (Table III: fc = 0.3591, fo = -0.2522)
      coulomb_negative: 0.7042      # [N m] [2] Table I: phi1 s0
      stiction: 0.7042              # [N m] [2] Table I: no breakaway peak
      stribeck_velocity: 0.179      # [rad/s] [2] Table I: 1/phi2
    limits:
      voltage: 48.0                 # [V] assumed: as joint 1
      current: 8.7                  # [A] derived: 87 / (100 x 0.10)
      torque: 87.0                  # [N m] [1] tau_j_max
  - joint: joint5
    gear_ratio: 100.0               # [-] assumed: as joint 1
    motor:
      torque_constant: 0.05         # [N m/A] assumed: smaller wrist motor; 12 N m / 100 = 0.12 N m -> 2.4 A
      back_emf_constant: 0.05       # [V s/rad] = K_tau in SI units, assumed
      armature_resistance: 1.5      # [ohm] assumed: ~50 W low-voltage servomotor
      armature_inductance: 0.8e-3   # [H] assumed: L/R ~ 0.5 ms
      rotor_inertia: 1.0e-5         # [kg m^2] assumed: reflects to 0.1 kg m^2 at the joint
    transmission:
      stiffness: 5.0e+3             # [N m/rad] assumed: smaller harmonic drive than joints 1-4
      damping: 1.0                  # [N m s/rad] assumed: damping ratio 0.05 (~76 Hz mode)
    friction:
      viscous: 0.0                  # [N m s/rad] [2] Table I: no viscous term (Table III: fv = 0.1023)
      coulomb_positive: 0.3738      # [N m] [2] Table I: phi1 (1 - s0), phi1 = 0.83904, phi2 = 8.3469, phi3 = 0.026226 (Table III: fc = 0.2669, fo = 0.0045)
      coulomb_negative: 0.4653      # [N m] [2] Table I: phi1 s0
      stiction: 0.4653              # [N m] [2] Table I: no breakaway peak
      stribeck_velocity: 0.120      # [rad/s] [2] Table I: 1/phi2
    limits:
      voltage: 48.0                 # [V] assumed: as joint 1
      current: 2.4                  # [A] derived: 12 / (100 x 0.05)
      torque: 12.0                  # [N m] [1] tau_j_max
  - joint: joint6
    gear_ratio: 100.0               # [-] assumed: as joint 1
    motor:
      torque_constant: 0.05         # [N m/A] assumed: as joint 5
      back_emf_constant: 0.05       # [V s/rad] = K_tau in SI units, assumed
      armature_resistance: 1.5      # [ohm] assumed: as joint 5
      armature_inductance: 0.8e-3   # [H] assumed: as joint 5
      rotor_inertia: 1.0e-5         # [kg m^2] assumed: as joint 5
    transmission:
      stiffness: 5.0e+3             # [N m/rad] assumed: as joint 5
      damping: 1.1                  # [N m s/rad] assumed: damping ratio 0.05 (~72 Hz mode)
    friction:
      viscous: 0.0                  # [N m s/rad] [2] Table I: no viscous term (Table III: fv = -0.0132, unphysical sign)
      coulomb_positive: 0.1785      # [N m] [2] Table I: phi1 (1 - s0), phi1 = 0.30301, phi2 = 17.133, phi3 = -0.021047 (Table III: fc = 0.1658, fo = 0.0910)
      coulomb_negative: 0.1245      # [N m] [2] Table I: phi1 s0
      stiction: 0.1785              # [N m] [2] Table I: no breakaway peak
      stribeck_velocity: 0.0584     # [rad/s] [2] Table I: 1/phi2
    limits:
      voltage: 48.0                 # [V] assumed: as joint 1
      current: 2.4                  # [A] derived: 12 / (100 x 0.05)
      torque: 12.0                  # [N m] [1] tau_j_max
  - joint: joint7
    gear_ratio: 100.0               # [-] assumed: as joint 1
    motor:
      torque_constant: 0.05         # [N m/A] assumed: as joint 5
      back_emf_constant: 0.05       # [V s/rad] = K_tau in SI units, assumed
      armature_resistance: 1.5      # [ohm] assumed: as joint 5
      armature_inductance: 0.8e-3   # [H] assumed: as joint 5
      rotor_inertia: 1.0e-5         # [kg m^2] assumed: as joint 5
    transmission:
      stiffness: 5.0e+3             # [N m/rad] assumed: as joint 5
      damping: 0.48                 # [N m s/rad] assumed: damping ratio 0.05 (~165 Hz mode; link-7 inertia is small)
    friction:
      viscous: 0.0                  # [N m s/rad] [2] Table I: no viscous term (Table III: fv = 0.0638)
      coulomb_positive: 0.2773      # [N m] [2] Table I: phi1 (1 - s0), phi1 = 0.56489, phi2 = 10.336, phi3 = 0.0035526 (Table III: fc = 0.2109, fo = -0.0127)
      coulomb_negative: 0.2876      # [N m] [2] Table I: phi1 s0
      stiction: 0.2876              # [N m] [2] Table I: no breakaway peak
      stribeck_velocity: 0.0968     # [rad/s] [2] Table I: 1/phi2
    limits:
      voltage: 48.0                 # [V] assumed: as joint 1
      current: 2.4                  # [A] derived: 12 / (100 x 0.05)
      torque: 12.0                  # [N m] [1] tau_j_max
