# puma560_dh: Unimation PUMA 560, standard Denavit-Hartenberg table (Koditschek 1987 sec. 3.1.2
# convention: {}^{i-1}F_i = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)).
# puma560.urdf is GENERATED from this file by gen_puma560_urdf.py; edit here, then re-run the script.
#
# Sources:
#  [1] B. Armstrong, O. Khatib, J. Burdick, "The explicit dynamic model and inertial parameters of the
#      PUMA 560 arm", Proc. IEEE Int. Conf. Robotics and Automation (ICRA), San Francisco, 1986,
#      pp. 510-518. (masses, centres of mass, inertias; Table 7 maximum joint torques)
#  [2] P. I. Corke, Robotics Toolbox for Python, file roboticstoolbox/models/DH/Puma560.py (standard-DH
#      re-tabulation of [1] in SI units, links 3-5 with Y/Z swapped to suit standard DH; cites [3]).
#      The same numbers are in Robotics Toolbox for MATLAB, models/mdl_puma560.m, except d1 = 0 there.
#  [3] P. I. Corke, B. Armstrong-Helouvry, "A search for consensus among model parameters reported for
#      the PUMA 560 robot", Proc. IEEE ICRA 1994, San Diego, pp. 1608-1613.
#  [4] P. I. Corke, "Visual Control of Robots: High-Performance Visual Servoing", Research Studies
#      Press, 1996, Table 2.21 (load-referenced maximum joint speeds). Values taken as quoted in a
#      third-party code base that cites this table; NOT checked against the book here.
#  [5] J.-C. Wang, C.-C. Chen (as cited in [2]), "A combined optimization method for solving the
#      inverse kinematics problem of mechanical manipulators", IEEE Trans. Robotics and Automation
#      7(4), 1991, p. 489- : joint angle limits, in the zero convention of [2].
#
# Conventions of this file:
#  * angles in rad, lengths in m, masses in kg, inertias in kg m^2, torques in N m.
#  * theta is the constant offset added to q (all zero for the PUMA in [2]).
#  * com: centre of mass of link i in DH frame i (the frame at the DISTAL end of link i), as in [2].
#  * inertia: [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the COM, DH-frame-i axes. NOTE the toolbox [2]
#    stores [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]; every PUMA product of inertia is zero, so the order change
#    does not matter here.
#  * zero pose (q = 0) is the toolbox's "qz": upper arm horizontal, forearm vertical ("L" shape);
#    [2] uses Paul's sign of alpha (zero pose is a "righty" arm; Lee's tables give the opposite signs).
#  * velocity and effort are joint-side limits (rad/s, N m).
name: puma560_dh
joints:
  - name: joint1
    type: revolute
    a: 0.0                        # [m] [2]
    alpha: 1.5707963267948966     # [rad] pi/2, [2]
    d: 0.672                      # [m] [2] "from mounting surface to shoulder axis" (MATLAB mdl_puma560.m uses d1 = 0 with a separate base offset)
    theta: 0.0                    # [rad] [2]
    lower: -2.792526803190927     # [rad] -160 deg, [2] (limits from [5])
    upper: 2.792526803190927      # [rad] +160 deg, [2] (from [5])
    velocity: 1.92                # [rad/s] [4] Table 2.21, as quoted (see header)
    effort: -97.6                  # [N m] [1] Table 7 maximum torque, as quoted by a secondary source (not checked against [1])
    mass: 10.0                    # [kg] assumed: [1]/[2] give m1 = 0 ("Armstrong found no value"); a non-zero mass is needed for a physical link. With the COM on the joint-1 axis it changes neither M(q) nor k(q) of the fixed-base arm.
    com: [0.0, 0.0, 0.0]          # [m] [2] (on the joint-1 axis, at the shoulder)
    inertia: [0.25, 0.35, 0.25, 0.0, 0.0, 0.0]   # [kg m^2] Iyy = 0.35 (about the joint-1 axis, which is y1) from [1]/[2]. Ixx = Izz = 0.25 assumed: [2] gives 0, which violates Ixx+Izz >= Iyy; 0.25 is a solid cylinder of 10 kg, radius 0.26 m, height 0.3 m (transverse moment). Neither enters the fixed-base dynamics.
  - name: joint2
    type: revolute
    a: 0.4318                     # [m] [2]
    alpha: 0.0                    # [rad] [2]
    d: 0.0                        # [m] [2]
    theta: 0.0                    # [rad] [2]
    lower: -0.7853981633974483    # [rad] -45 deg, [2] (from [5])
    upper: 3.9269908169872414     # [rad] 225 deg, [2] (from [5])
    velocity: 1.51                # [rad/s] [4] Table 2.21, as quoted
    effort: 186.4                 # [N m] [1] Table 7, as quoted
    mass: 17.4                    # [kg] [1], [2]
    com: [-0.3638, 0.006, 0.2275] # [m] [2] (COG corrected 8/95 per [2]'s notes)
    inertia: [0.13, 0.524, 0.539, 0.0, 0.0, 0.0]  # [kg m^2] [1], [2]
  - name: joint3
    type: revolute
    a: 0.0203                     # [m] [2]
    alpha: -1.5707963267948966    # [rad] -pi/2, [2]
    d: 0.15005                    # [m] [2] (changed to 150.05 mm in 1995 "closer to data from Lee, AKB86 and Tarn", per [2])
    theta: 0.0                    # [rad] [2]
    lower: -3.9269908169872414    # [rad] -225 deg, [2] (from [5])
    upper: 0.7853981633974483     # [rad] 45 deg, [2] (from [5])
    velocity: 2.40                # [rad/s] [4] Table 2.21, as quoted
    effort: 89.4                  # [N m] [1] Table 7, as quoted
    mass: 4.8                     # [kg] [1], [2]
    com: [-0.0203, -0.0141, 0.070] # [m] [2]
    inertia: [0.074, 0.086, 0.0125, 0.0, 0.0, 0.0]  # [kg m^2] Iyy, Izz from [1]/[2]. Ixx CORRECTED from the published 0.066 to 0.074: (0.066, 0.086, 0.0125) violates the triangle inequality Ixx+Izz >= Iyy (0.0785 < 0.086), i.e. no rigid body has it. 0.074 is the smallest round value that restores it (0.0865 >= 0.086); it changes the joint-1 inertia by < 0.01 kg m^2.
  - name: joint4
    type: revolute
    a: 0.0                        # [m] [2]
    alpha: 1.5707963267948966     # [rad] pi/2, [2]
    d: 0.4318                     # [m] [2]
    theta: 0.0                    # [rad] [2]
    lower: -1.9198621771937625    # [rad] -110 deg, [2] (from [5])
    upper: 2.9670597283903604     # [rad] 170 deg, [2] (from [5])
    velocity: 5.34                # [rad/s] [4] Table 2.21, as quoted
    effort: 24.2                  # [N m] [1] Table 7, as quoted
    mass: 0.82                    # [kg] [1], [2]
    com: [0.0, 0.019, 0.0]        # [m] [2]
    inertia: [1.8e-3, 1.3e-3, 1.8e-3, 0.0, 0.0, 0.0]  # [kg m^2] [1], [2]
  - name: joint5
    type: revolute
    a: 0.0                        # [m] [2]
    alpha: -1.5707963267948966    # [rad] -pi/2, [2]
    d: 0.0                        # [m] [2]
    theta: 0.0                    # [rad] [2]
    lower: -1.7453292519943295    # [rad] -100 deg, [2] (from [5])
    upper: 1.7453292519943295     # [rad] 100 deg, [2] (from [5])
    velocity: 5.09                # [rad/s] [4] Table 2.21, as quoted
    effort: 20.1                  # [N m] [1] Table 7, as quoted
    mass: 0.34                    # [kg] [1], [2]
    com: [0.0, 0.0, 0.0]          # [m] [2]
    inertia: [0.3e-3, 0.4e-3, 0.3e-3, 0.0, 0.0, 0.0]  # [kg m^2] [1], [2]
  - name: joint6
    type: revolute
    a: 0.0                        # [m] [2]
    alpha: 0.0                    # [rad] [2]
    d: 0.0                        # [m] [2] (frame 6 at the wrist centre; the 56.25 mm flange offset is not part of this table)
    theta: 0.0                    # [rad] [2]
    lower: -4.642575810304916     # [rad] -266 deg, [2] (from [5])
    upper: 4.642575810304916      # [rad] 266 deg, [2] (from [5])
    velocity: 5.74                # [rad/s] [4] Table 2.21, as quoted
    effort: 21.3                  # [N m] [1] Table 7, as quoted
    mass: 0.09                    # [kg] [1], [2]
    com: [0.0, 0.0, 0.032]        # [m] [2]
    inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0.0, 0.0, 0.0]  # [kg m^2] [1], [2]
