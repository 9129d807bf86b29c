<?xml version="1.0"?>
<!-- Franka Emika Panda (7-DOF, torque-sensed, no hand). SI units (m, kg, kg m^2, rad, rad/s, N m).
     Kinematics: Franka's published modified (Craig) DH table [1] (Joint i: a, d, alpha; the frame
     of link i is Rx(alpha_i) Tx(a_i) Rz(q_i) Tz(d_i) from link i-1), converted to URDF joint
     origins xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0); identical to the joint
     origins of franka_description (frankaemika/franka_ros, robots/panda_arm.xacro).
     Joint limits: Franka "Limits for Panda" [1] (q_min/q_max, dq_max, tau_j_max).
     Inertial parameters: Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca, "Dynamic Identification
     of the Franka Emika Panda Robot With Retrieval of Feasible Parameters Using Penalty-Based
     Optimization", IEEE RA-L 4(4), 2019, pp. 4147-4154, supplementary material (rev. Oct. 15 2019)
     Tables VIII (mass, COM) and IX (inertia about the COM, link-frame axes), column p-hat [2].
     They are link-frame quantities of the DH frames above, so they go in unchanged (rpy 0 0 0).
     Link 1: c1z is "don't care" in [2] (it does not enter the fixed-base dynamics); -0.175 m is the
     value of the other (LMI-SDP, delta) solution in the same Table VIII. The large I1xx, I1yy of [2]
     likewise do not enter the fixed-base dynamics.
     [1] Franka Emika, FCI documentation, "Robot and interface specifications / control parameters"
         (repository frankaemika/docs: source/control_parameters.rst, control-parameters-joint-panda.csv).
     [2] supplementary PDF in repository marcocognetti/FrankaEmikaPandaDynModel
         (pdf/RA-L_2019_PandaDynIdent_SUPPLEMENTARY_MATERIAL.pdf); same numbers in
         franka_description robots/common/inertial.yaml.
     Collision shapes are ROUGH ENVELOPES: the self-collision capsules of franka_description's
     panda_arm.xacro (safety_distance 0), each written as a cylinder plus two end spheres (URDF has
     no capsule); the small second capsule of link 7 is omitted. Not measured geometry; adjacent
     links overlap at the joints. -->
<robot name="panda">
  <link name="base_link">
    <!-- fixed base (link 0); no inertial: it never moves -->
    <collision>
      <origin xyz="-0.075 0.0 0.06" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.06 0.0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.09 0.0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint1" type="revolute">
    <!-- DH [1] joint 1: a=0.0 d=0.333 alpha=0 -->
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.333" rpy="0.0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <!-- [2] Table VIII/IX, p-hat -->
      <origin xyz="0.003875 0.002081 -0.175" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0.0 -0.1915" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.283"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.05" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.333" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint2" type="revolute">
    <!-- DH [1] joint 2: a=0.0 d=0.0 alpha=-pi/2 -->
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <!-- [2] Table VIII/IX, p-hat -->
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint3" type="revolute">
    <!-- DH [1] joint 3: a=0.0 d=0.316 alpha=pi/2 -->
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.0 -0.316 0.0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <!-- [2] Table VIII/IX, p-hat -->
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0.0 -0.145" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.22" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint4" type="revolute">
    <!-- DH [1] joint 4: a=0.0825 d=0.0 alpha=pi/2 -->
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0825 0.0 0.0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <!-- [2] Table VIII/IX, p-hat -->
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="joint5" type="revolute">
    <!-- DH [1] joint 5: a=-0.0825 d=0.384 alpha=-pi/2 -->
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="-0.0825 0.384 0.0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12.0"/>
  </joint>
  <link name="link5">
    <inertial>
      <!-- [2] Table VIII/IX, p-hat -->
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0.0 -0.26" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.21" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.31" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.08 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.025" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.08 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.025"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.08 -0.2" rpy="0 0 0"/>
      <geometry><sphere radius="0.025"/></geometry>
    </collision>
  </link>
  <joint name="joint6" type="revolute">
    <!-- DH [1] joint 6: a=0.0 d=0.0 alpha=pi/2 -->
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12.0"/>
  </joint>
  <link name="link6">
    <inertial>
      <!-- [2] Table VIII/IX, p-hat -->
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0.0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.01" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.07" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="joint7" type="revolute">
    <!-- DH [1] joint 7: a=0.088 d=0.0 alpha=pi/2 -->
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0.088 0.0 0.0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12.0"/>
  </joint>
  <link name="link7">
    <inertial>
      <!-- [2] Table VIII/IX, p-hat -->
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
    <collision>
      <origin xyz="0.0 0.0 0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0 0.0 -0.06" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="tool_joint" type="fixed">
    <!-- flange: DH [1] "Flange" row, d = 0.107 (franka_description link8) -->
    <parent link="link7"/>
    <child link="tool"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
