<?xml version="1.0"?>
<!-- planar_2link: two-link direct-drive arm moving in a VERTICAL plane (joint axes horizontal, so
     gravity acts), with the kinematic and inertial parameters of the "Pelican" prototype robot
     (CICESE, Mexico): R. Kelly, V. Santibanez, A. Loria, "Control of Robot Manipulators in Joint
     Space", Springer, 2005, chapter 5 (Pelican case study), as quoted in the repository
     JCLArriaga5/trajectory-simulation-pelican-robot (pelcnrbt/utils.py), which cites the book:
       l1 = l2 = 0.26 m, lc1 = 0.0983 m, lc2 = 0.0229 m, m1 = 6.5225 kg, m2 = 2.0458 kg,
       I1 = 0.1213 kg m^2, I2 = 0.01616 kg m^2 (about the COM, about the joint-axis direction).
     NOT checked against the book itself here.
     Conventions: the arm moves in the y-z plane, both joint axes along +x; at q = 0 both links hang
     straight down (-z), as in the book (x_book = l sin q, y_book = -l cos q maps to our y, z), so the
     gravity vector of the book, g(q) = (m1 lc1 + m2 l1) g sin q1 + m2 lc2 g sin(q1+q2) (2nd term in
     both rows), is reproduced.
     ASSUMED: the shoulder height (0.6 m above base_link), the two moments of inertia not about the
     joint axis (Iyy = I about the axis, Izz about the link's long axis, chosen to satisfy the
     triangle inequalities), and all collision shapes. Link 2's collision box is offset 0.07 m along
     the joint axis (it sits beside link 1, as on the real arm), which affects no dynamics.
     Collision shapes are ROUGH ENVELOPES, not measured geometry. Units SI. -->
<robot name="planar_2link">
  <link name="base_link">
    <!-- fixed base; no inertial: it never moves -->
    <collision>
      <!-- approximation: pedestal and shoulder-motor housing behind the plane of motion (x < 0) -->
      <origin xyz="-0.11 0 0.325" rpy="0 0 0"/>
      <geometry><box size="0.15 0.15 0.65"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.6" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <!-- limits assumed: +-pi range, 5 rad/s; effort 150 N m assumed (see planar_2link.yaml) -->
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="5.0" effort="150.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <!-- m1, lc1, I1 from Kelly et al. (see header); Iyy = I1 and Izz = 0.02 assumed -->
      <origin xyz="0 0 -0.0983" rpy="0 0 0"/>
      <mass value="6.5225"/>
      <inertia ixx="abc" old_ixx="0.1213" ixy="0" ixz="0" iyy="0.1213" iyz="0" izz="0.02"/>
    </inertial>
    <collision>
      <!-- approximation: link 1 as a 6 cm square bar from the shoulder past the elbow -->
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.32"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <!-- l1 = 0.26 m along the link (Kelly et al.) -->
    <origin xyz="0 0 -0.26" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <!-- limits assumed: +-pi range, 5 rad/s; effort 15 N m assumed (see planar_2link.yaml) -->
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="5.0" effort="15.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <!-- m2, lc2, I2 from Kelly et al. (see header); Iyy = I2 and Izz = 0.002 assumed -->
      <origin xyz="0 0 -0.0229" rpy="0 0 0"/>
      <mass value="2.0458"/>
      <inertia ixx="0.01616" ixy="0" ixz="0" iyy="0.01616" iyz="0" izz="0.002"/>
    </inertial>
    <collision>
      <!-- approximation: link 2 as a 4 cm square bar, beside link 1 along the joint axis -->
      <origin xyz="0.07 0 -0.13" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.30"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <!-- end-effector at the tip, l2 = 0.26 m (Kelly et al.) -->
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.26" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
