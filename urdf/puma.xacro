<?xml version="1.0"?>
<!-- The six-joint Puma arm, one macro for every preset (Universal_Robots_ROS2_Description style).
     Parameters come from config/<arm>.yaml (mm, degrees), converted here to SI.
     All link frames are parallel to LAB at JntAng = 0 (TR 259 §3.1, notes item 15). -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" xmlns:drake="http://drake.mit.edu">

  <!-- A link's inertial from config/<arm>.yaml's dynamics.links - mass [kg], centre of mass
       [mm] and the inertia about it [kg m^2] (ixx, iyy, izz, ixy, ixz, iyz), in the link frame. -->
  <xacro:macro name="puma_inertial" params="spec">
    <inertial>
      <origin xyz="${spec['com_mm'][0] / 1000.0} ${spec['com_mm'][1] / 1000.0} ${spec['com_mm'][2] / 1000.0}"
              rpy="0 0 0"/>
      <mass value="${spec['mass_kg']}"/>
      <inertia ixx="${spec['inertia_kgm2'][0]}" iyy="${spec['inertia_kgm2'][1]}"
               izz="${spec['inertia_kgm2'][2]}" ixy="${spec['inertia_kgm2'][3]}"
               ixz="${spec['inertia_kgm2'][4]}" iyz="${spec['inertia_kgm2'][5]}"/>
    </inertial>
  </xacro:macro>

  <!-- A joint's friction, joint side, from the motor's (dynamics.motors) - viscous B G^2 and
       Coulomb |G| (|Tc+| + |Tc-|) / 2 (URDF has one Coulomb value; Robot.friction keeps both). -->
  <xacro:macro name="puma_joint_dynamics" params="motor">
    <dynamics damping="${motor['viscous_nms'] * motor['gear'] ** 2}"
              friction="${math.fabs(motor['gear']) * (math.fabs(motor['coulomb_pos_nm']) + math.fabs(motor['coulomb_neg_nm'])) / 2.0}"/>
  </xacro:macro>

  <!-- A joint's motor, where each tool reads one (dynamics.motors): ROS's SimpleTransmission
       with the gear ratio G as its mechanical reduction, and Drake's rotor inertia Jm and gear
       ratio, from which Drake adds the reflected inertia Jm G^2 to the mass matrix, as
       puma_head does (its armature). MuJoCo reads neither: puma_head.sim sets its armature. -->
  <xacro:macro name="puma_transmission" params="joint motor">
    <transmission name="${joint}_transmission">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="${joint}">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      </joint>
      <actuator name="${joint}_motor">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
        <mechanicalReduction>${motor['gear']}</mechanicalReduction>
        <drake:rotor_inertia value="${motor['jm_kgm2']}"/>
        <drake:gear_ratio value="${motor['gear']}"/>
      </actuator>
    </transmission>
  </xacro:macro>

  <!-- A pure frame's inertial - explicitly none, so that no tool invents one (PyBullet gives a
       link without <inertial> 1 kg and a unit inertia). -->
  <xacro:macro name="zero_inertial">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </xacro:macro>

  <xacro:macro name="puma_joint_axis" params="spec">
    <xacro:if value="${spec['axis'] == 'x'}"><axis xyz="${spec['sense']} 0 0"/></xacro:if>
    <xacro:if value="${spec['axis'] == 'y'}"><axis xyz="0 ${spec['sense']} 0"/></xacro:if>
    <xacro:if value="${spec['axis'] == 'z'}"><axis xyz="0 0 ${spec['sense']}"/></xacro:if>
  </xacro:macro>

  <xacro:macro name="puma_joint_limit" params="spec">
    <limit lower="${radians(spec['lower_deg'])}" upper="${radians(spec['upper_deg'])}"
           velocity="${radians(spec['velocity_deg_s'])}" effort="${spec['effort']}"/>
  </xacro:macro>

  <!-- The arm. `parent` is the link the base is bolted to (LAB); `config` the loaded YAML.
       Links - base_link, link1 ... link6; link6's origin is the wrist centre. -->
  <xacro:macro name="puma" params="parent config">
    <xacro:property name="k" value="${config['kinematics']}"/>
    <xacro:property name="jt" value="${config['joints']}"/>
    <xacro:property name="ph" value="${config['physical']}"/>
    <xacro:property name="a2" value="${k['a2_mm'] / 1000.0}"/>
    <xacro:property name="a3" value="${k['a3_mm'] / 1000.0}"/>
    <xacro:property name="d3" value="${k['d3_mm'] / 1000.0}"/>
    <xacro:property name="d4" value="${k['d4_mm'] / 1000.0}"/>
    <xacro:property name="hp" value="${ph['pedestal_height_mm'] / 1000.0}"/>
    <xacro:property name="rp" value="${ph['pedestal_radius_mm'] / 1000.0}"/>
    <xacro:property name="rc" value="${ph['column_radius_mm'] / 1000.0}"/>
    <xacro:property name="wu" value="${ph['upper_arm_width_mm'] / 1000.0}"/>
    <xacro:property name="rf" value="${ph['forearm_radius_mm'] / 1000.0}"/>
    <xacro:property name="rw" value="${ph['wrist_radius_mm'] / 1000.0}"/>
    <!-- gap - the clearance between the shapes of two links joined by a joint, 3 mm (PyBullet
         pads each cylinder by 1 mm), so that a tool without the SRDF finds no contact in any
         configuration (tests/test_collision.py). Each joint's two links are kept apart by a
         plane or a cylinder about the joint's axis, which the joint's turning leaves in place - J2 and J3, planes across Y (the upper arm
         lies outboard of the forearm, as a Puma's does, from ya to yb); J4 - a plane across the
         forearm; J5 and J6 - link6 starts beyond link5's wrist cylinder. -->
    <xacro:property name="gap" value="0.003"/>
    <xacro:property name="ya" value="${d3 + 1.2 * rf + gap}"/>
    <xacro:property name="yb" value="${ya + 0.6 * wu}"/>
    <xacro:property name="dyn" value="${config['dynamics']['links']}"/>
    <xacro:property name="mot" value="${config['dynamics']['motors']}"/>

    <!-- VAL's BASE (TR 259 §3.1) - identity here; puma_head.Robot(base=...) moves it. -->
    <joint name="base" type="fixed">
      <parent link="${parent}"/>
      <child link="base_link"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </joint>
    <!-- base_link - the Puma's own base frame; axes as LAB. Origin at J1 meets J2. -->
    <link name="base_link">
      <visual>
        <origin xyz="0 0 ${-hp / 2 - rc}" rpy="0 0 0"/>
        <geometry><cylinder radius="${rp}" length="${hp - 2 * rc}"/></geometry>
        <material name="puma_grey"><color rgba="0.55 0.56 0.58 1"/></material>
      </visual>
      <collision>
        <origin xyz="0 0 ${-hp / 2 - rc}" rpy="0 0 0"/>
        <geometry><cylinder radius="${rp}" length="${hp - 2 * rc}"/></geometry>
      </collision>
      <xacro:zero_inertial/>
    </link>

    <joint name="j1" type="revolute">
      <parent link="base_link"/>
      <child link="link1"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <xacro:puma_joint_axis spec="${jt['j1']}"/>
      <xacro:puma_joint_limit spec="${jt['j1']}"/>
      <xacro:puma_joint_dynamics motor="${mot['j1']}"/>
    </joint>
    <!-- link1 - the trunk, turning about LAB Z - the column, the shoulder housing on the J2 axis
         behind it, and the shoulder's hub out to the upper arm (stopping gap short of it). -->
    <link name="link1">
      <visual>
        <origin xyz="0 0 ${-rc / 2 - rc / 4}" rpy="0 0 0"/>
        <geometry><cylinder radius="${rc}" length="${1.5 * rc}"/></geometry>
        <material name="puma_cream"><color rgba="0.93 0.90 0.80 1"/></material>
      </visual>
      <collision>
        <origin xyz="0 0 ${-rc / 2 - rc / 4}" rpy="0 0 0"/>
        <geometry><cylinder radius="${rc}" length="${1.5 * rc}"/></geometry>
      </collision>
      <visual>
        <origin xyz="0 ${-rc / 2} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${rc}" length="${rc}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="0 ${-rc / 2} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${rc}" length="${rc}"/></geometry>
      </collision>
      <visual>
        <origin xyz="0 ${(ya - gap) / 2} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wu / 2}" length="${ya - gap}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="0 ${(ya - gap) / 2} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wu / 2}" length="${ya - gap}"/></geometry>
      </collision>
      <xacro:puma_inertial spec="${dyn['link1']}"/>
    </link>

    <joint name="j2" type="revolute">
      <parent link="link1"/>
      <child link="link2"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <xacro:puma_joint_axis spec="${jt['j2']}"/>
      <xacro:puma_joint_limit spec="${jt['j2']}"/>
      <xacro:puma_joint_dynamics motor="${mot['j2']}"/>
    </joint>
    <!-- link2 - the upper arm, along +X at zero, outboard of the forearm (y from ya to yb) - a
         hub on the J2 axis, the beam, and a hub on the J3 axis. -->
    <link name="link2">
      <xacro:property name="yc" value="${(ya + yb) / 2}"/>
      <visual>
        <origin xyz="0 ${yc} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wu / 2}" length="${yb - ya}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="0 ${yc} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wu / 2}" length="${yb - ya}"/></geometry>
      </collision>
      <visual>
        <origin xyz="${a2 / 2} ${yc} 0" rpy="0 0 0"/>
        <geometry><box size="${a2} ${yb - ya} ${wu}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="${a2 / 2} ${yc} 0" rpy="0 0 0"/>
        <geometry><box size="${a2} ${yb - ya} ${wu}"/></geometry>
      </collision>
      <visual>
        <origin xyz="${a2} ${yc} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wu / 2}" length="${yb - ya}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="${a2} ${yc} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${wu / 2}" length="${yb - ya}"/></geometry>
      </collision>
      <xacro:puma_inertial spec="${dyn['link2']}"/>
    </link>

    <joint name="j3" type="revolute">
      <parent link="link2"/>
      <child link="link3"/>
      <origin xyz="${a2} ${d3} 0" rpy="0 0 0"/>
      <xacro:puma_joint_axis spec="${jt['j3']}"/>
      <xacro:puma_joint_limit spec="${jt['j3']}"/>
      <xacro:puma_joint_dynamics motor="${mot['j3']}"/>
    </joint>
    <!-- link3 - the elbow. The forearm offset a3 points back toward the shoulder (-X at zero) -
         a real Puma is chiral (notes item 15). The elbow's hub reaches out to the upper arm
         (stopping gap short of it); the inner forearm stops gap short of link4. -->
    <link name="link3">
      <xacro:property name="h0" value="${-0.35 * wu}"/>
      <xacro:property name="h1" value="${ya - gap - d3}"/>
      <visual>
        <origin xyz="0 ${(h0 + h1) / 2} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${0.55 * wu}" length="${h1 - h0}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="0 ${(h0 + h1) / 2} 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${0.55 * wu}" length="${h1 - h0}"/></geometry>
      </collision>
      <visual>
        <origin xyz="${-a3} 0 ${(0.5 * d4 - gap) / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${1.2 * rf}" length="${0.5 * d4 - gap}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="${-a3} 0 ${(0.5 * d4 - gap) / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${1.2 * rf}" length="${0.5 * d4 - gap}"/></geometry>
      </collision>
      <xacro:puma_inertial spec="${dyn['link3']}"/>
    </link>

    <joint name="j4" type="revolute">
      <parent link="link3"/>
      <child link="link4"/>
      <origin xyz="${-a3} 0 ${0.5 * d4}" rpy="0 0 0"/>
      <xacro:puma_joint_axis spec="${jt['j4']}"/>
      <xacro:puma_joint_limit spec="${jt['j4']}"/>
      <xacro:puma_joint_dynamics motor="${mot['j4']}"/>
    </joint>
    <!-- link4 - the outer forearm, turning about its own axis (+Z at zero). It stops 1.1 rw
         short of the wrist centre, where link5's wrist housing begins - a forearm drawn to the
         wrist centre would strike the flange whenever J5 bent past ~60 deg, which a Puma's
         forked wrist does not. -->
    <link name="link4">
      <visual>
        <origin xyz="0 0 ${(0.5 * d4 - 1.1 * rw) / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${rf}" length="${0.5 * d4 - 1.1 * rw}"/></geometry>
        <material name="puma_cream"/>
      </visual>
      <collision>
        <origin xyz="0 0 ${(0.5 * d4 - 1.1 * rw) / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${rf}" length="${0.5 * d4 - 1.1 * rw}"/></geometry>
      </collision>
      <xacro:puma_inertial spec="${dyn['link4']}"/>
    </link>

    <joint name="j5" type="revolute">
      <parent link="link4"/>
      <child link="link5"/>
      <origin xyz="0 0 ${0.5 * d4}" rpy="0 0 0"/>
      <xacro:puma_joint_axis spec="${jt['j5']}"/>
      <xacro:puma_joint_limit spec="${jt['j5']}"/>
      <xacro:puma_joint_dynamics motor="${mot['j5']}"/>
    </joint>
    <!-- link5 - the wrist, bending about +Y at zero; its origin is the wrist centre. -->
    <link name="link5">
      <visual>
        <origin xyz="0 0 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${rw}" length="${2.2 * rw}"/></geometry>
        <material name="puma_grey"/>
      </visual>
      <collision>
        <origin xyz="0 0 0" rpy="${pi / 2} 0 0"/>
        <geometry><cylinder radius="${rw}" length="${2.2 * rw}"/></geometry>
      </collision>
      <xacro:puma_inertial spec="${dyn['link5']}"/>
    </link>

    <joint name="j6" type="revolute">
      <parent link="link5"/>
      <child link="link6"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <xacro:puma_joint_axis spec="${jt['j6']}"/>
      <xacro:puma_joint_limit spec="${jt['j6']}"/>
      <xacro:puma_joint_dynamics motor="${mot['j6']}"/>
    </joint>
    <!-- link6 - the flange plate, turning about the approach axis (+Z at zero). It starts gap
         beyond link5's wrist cylinder (z = rw + gap), so that no turn of J5 or J6 brings them
         together; the wrist cylinder covers the plate's root. -->
    <link name="link6">
      <xacro:property name="z0" value="${rw + gap}"/>
      <xacro:property name="zf" value="${k['flange_mm'] / 1000.0}"/>
      <visual>
        <origin xyz="0 0 ${(zf + z0) / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${0.6 * rw}" length="${zf - z0}"/></geometry>
        <material name="puma_grey"/>
      </visual>
      <collision>
        <origin xyz="0 0 ${(zf + z0) / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${0.6 * rw}" length="${zf - z0}"/></geometry>
      </collision>
      <xacro:puma_inertial spec="${dyn['link6']}"/>
    </link>

    <xacro:puma_transmission joint="j1" motor="${mot['j1']}"/>
    <xacro:puma_transmission joint="j2" motor="${mot['j2']}"/>
    <xacro:puma_transmission joint="j3" motor="${mot['j3']}"/>
    <xacro:puma_transmission joint="j4" motor="${mot['j4']}"/>
    <xacro:puma_transmission joint="j5" motor="${mot['j5']}"/>
    <xacro:puma_transmission joint="j6" motor="${mot['j6']}"/>
  </xacro:macro>
</robot>
