<?xml version="1.0"?>
<!-- my_arm: the example arm of docs/new-robot.md, a two-link arm in a vertical plane (both joint
     axes along +x, horizontal, so gravity acts; at q = 0 both links hang straight down, -z).
     A made-up arm, not a real one: every number is ASSUMED, chosen to be easy to check by hand.
     Links are uniform bars: the COM at mid-length, Ixx = Iyy = m L^2 / 12 (plus a little for the
     bar's width), Izz small. Used as a bare URDF (`robot: my_arm.urdf`), so the actuators are
     the defaults of model/README.md ("A bare URDF as a robot"): an ideal torque source per joint,
     saturated at <limit effort>. Units SI. -->
<robot name="my_arm">
  <link name="base_link"/>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <!-- assumed: +-pi, 5 rad/s, 30 N m (the plant saturates the joint torque there) -->
    <limit lower="-3.14" upper="3.14" velocity="5.0" effort="30.0"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <!-- assumed: 1 kg bar of 0.3 m -->
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0077" ixy="0" ixz="0" iyy="0.0077" iyz="0" izz="0.0005"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.3"/></geometry>
    </collision>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <!-- assumed: +-pi, 5 rad/s, 15 N m -->
    <limit lower="-3.14" upper="3.14" velocity="5.0" effort="15.0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <!-- assumed: 0.6 kg bar of 0.25 m -->
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0032" ixy="0" ixz="0" iyy="0.0032" iyz="0" izz="0.0002"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.25"/></geometry>
    </collision>
  </link>
  <!-- the tool point at the forearm's tip (a fixed link: merged into the forearm, frame kept) -->
  <joint name="tool_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
