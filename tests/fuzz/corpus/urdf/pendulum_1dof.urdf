<?xml version="1.0"?>
<!-- pendulum_1dof: Koditschek 1987 sec. 2.1 "simple pendulum" in a HORIZONTAL plane, M th'' = tau.
     The joint axis is vertical (z, parallel to gravity), so gravity exerts no torque on the link.
     Hardware it stands for: the direct-drive DC motor of a Quanser Qube-Servo 3 turning its rotary
     arm (pendulum link removed). Source: Quanser, Qube-Servo 3 User Manual, sec. 2.4 "System
     Parameters", Table 2.2: rotary arm mass 0.095 kg, length (pivot to end of metal rod) 0.085 m.
     ASSUMED: the arm is a uniform rod of radius 4 mm starting at the pivot (the table gives only mass
     and length), so COM at 0.0425 m, I_zz(COM) = m (3 r^2 + L^2) / 12, I_xx = m r^2 / 2; the motor
     rotor and the attachment hub (rigid on the motor shaft) are in the YAML rotor_inertia, not here.
     Total inertia about the axis: link 2.2917e-4 + rotor/hub 2.0e-6 = 2.312e-4 kg m^2 (this is M).
     Joint height 0.11 m above the base origin and the housing box are assumed (a ~0.1 m cube).
     Collision shapes are ROUGH ENVELOPES, not measured geometry. Units SI. -->
<robot name="pendulum_1dof">
  <link name="base_link">
    <!-- fixed base (the servo housing); no inertial: it never moves -->
    <collision>
      <!-- approximation: 0.1 m cube housing below the arm -->
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <!-- axis vertical: the plane of motion is horizontal (Koditschek (1987), sec. 2.1) -->
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <!-- lower/upper: assumed +-pi simulation range (the real arm has no mechanical stop);
         velocity: no-load speed at the 10 V amplifier limit, 10 V / 0.0422 V s/rad = 236.97 rad/s;
         effort: K_tau x 1.8 A peak current = 0.0422 x 1.8 = 0.07596 N m (Table 2.2) -->
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="236.97" effort="0.07596"/>
  </joint>
  <link name="link1">
    <inertial>
      <!-- rotary arm, 0.095 kg (Table 2.2), uniform-rod distribution assumed (see header) -->
      <origin xyz="0.0425 0 0" rpy="0 0 0"/>
      <mass value="0.095"/>
      <inertia ixx="7.6e-07" ixy="0" ixz="0" iyy="5.7577916666666675e-05" iyz="0" izz="5.7577916666666675e-05"/>
    </inertial>
    <collision>
      <!-- approximation: the arm as a 6 mm radius rod from the pivot to the tip -->
      <origin xyz="0.0425 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.006" length="0.085"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <!-- end-effector frame at the tip of the arm, 0.085 m from the axis (Table 2.2 length) -->
    <parent link="link1"/>
    <child link="tool"/>
    <origin xyz="0.085 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
