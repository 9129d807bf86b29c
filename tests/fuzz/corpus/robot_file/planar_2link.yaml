# planar_2link: two-link direct-drive arm in a vertical plane (joint axes horizontal, gravity acts),
# with the link parameters of the "Pelican" prototype robot of CICESE, Mexico.
# Sources:
#  [1] R. Kelly, V. Santibanez, A. Loria, "Control of Robot Manipulators in Joint Space", Springer,
#      2005, chapter 5 (Pelican prototype: a 2-DOF vertical direct-drive arm). Link lengths, COM
#      distances, masses and inertias are used as quoted by the repository
#      JCLArriaga5/trajectory-simulation-pelican-robot (pelcnrbt/utils.py), which cites [1];
#      NOT checked against the book here (see planar_2link.urdf).
#  [2] D. E. Koditschek, "Lyapunov Analysis of Robot Motion", 1987 tutorial notes, sec. 3.2: direct-
#      drive arms (gear ratio 1, motor on the joint).
# EVERYTHING under actuators except gear_ratio is ASSUMED: no motor, amplifier or friction data for
# the Pelican were available to this project. Values are plausible for direct-drive brushless servos
# of ~150 N m and ~15 N m peak torque; the two torque limits are our recollection of the figures [1]
# states for the Pelican's motors, unverified here, so treat them as assumed too.
name: planar_2link
description: "Vertical-plane 2-link direct-drive arm with the Pelican (Kelly et al. 2005) link parameters; actuators assumed"
model:
  urdf: planar_2link.urdf       # path relative to this YAML file
  end_effector: tool            # URDF link at the tip of link 2
gravity: [0.0, 0.0, -9.81]      # [m/s^2] base frame z up; the joint axes (x) are horizontal, so gravity acts; [1] uses g = 9.81
actuators:
  - joint: joint1
    gear_ratio: 1.0                 # [-] [1], [2] direct drive
    motor:
      torque_constant: 5.0          # [N m/A] assumed: large direct-drive motor, 150 N m at 30 A
      back_emf_constant: 5.0        # [V s/rad] = K_tau in SI units (power balance), assumed like K_tau
      armature_resistance: 0.5      # [ohm] assumed: direct-drive servomotor of this torque class
      armature_inductance: 5.0e-3   # [H] assumed: L/R = 10 ms, large-diameter direct-drive winding
      rotor_inertia: 5.0e-3         # [kg m^2] assumed: rotor rigidly on link 1, in addition to I1 (1.4 % of the arm inertia M11 = 0.364 kg m^2 at q = 0)
    transmission:
      stiffness: 2.0e+4             # [N m/rad] assumed: rotor-to-link coupling of a direct drive is stiff; mode ~320 Hz at q = 0
      damping: 0.99                 # [N m s/rad] assumed: damping ratio 0.05 of that mode (links 0.36, rotor 5e-3 kg m^2 at q = 0)
    friction:
      viscous: 0.5                  # [N m s/rad] assumed: bearing and eddy-current losses, order 1 % of peak torque per rad/s
      coulomb: 2.0                  # [N m] assumed: ~1.3 % of peak torque (bearings, no gearing)
      stiction: 2.4                 # [N m] assumed: 1.2 x Coulomb
      stribeck_velocity: 0.05       # [rad/s] assumed: no gear train, broad Stribeck region
    limits:
      voltage: 48.0                 # [V] assumed: covers K_b x 5 rad/s + R x 30 A = 25 V + 15 V at full speed and current
      current: 30.0                 # [A] assumed: gives the 150 N m torque limit with K_tau = 5
      torque: 150.0                 # [N m] assumed: recollection of the Pelican shoulder-motor limit in [1], unverified
  - joint: joint2
    gear_ratio: 1.0                 # [-] [1], [2] direct drive
    motor:
      torque_constant: 1.0          # [N m/A] assumed: smaller direct-drive motor, 15 N m at 15 A
      back_emf_constant: 1.0        # [V s/rad] = K_tau in SI units (power balance), assumed like K_tau
      armature_resistance: 1.0      # [ohm] assumed: direct-drive servomotor of this torque class
      armature_inductance: 3.0e-3   # [H] assumed: L/R = 3 ms
      rotor_inertia: 5.0e-4         # [kg m^2] assumed: rotor rigidly on link 2, in addition to I2 (2.9 % of M22 = 0.0172 kg m^2)
    transmission:
      stiffness: 2.0e+3             # [N m/rad] assumed: stiff direct-drive coupling; mode ~320 Hz
      damping: 0.099                # [N m s/rad] assumed: damping ratio 0.05 of that mode (link 0.0172, rotor 5e-4 kg m^2)
    friction:
      viscous: 0.1                  # [N m s/rad] assumed: order 1 % of peak torque per rad/s
      coulomb: 0.5                  # [N m] assumed: ~3 % of peak torque
      stiction: 0.6                 # [N m] assumed: 1.2 x Coulomb
      stribeck_velocity: 0.05       # [rad/s] assumed: as joint 1
    limits:
      voltage: 48.0                 # [V] assumed: same supply as joint 1 (K_b x 5 rad/s + R x 15 A = 5 V + 15 V)
      current: 15.0                 # [A] assumed: gives the 15 N m torque limit with K_tau = 1
      torque: 15.0                  # [N m] assumed: recollection of the Pelican elbow-motor limit in [1], unverified
