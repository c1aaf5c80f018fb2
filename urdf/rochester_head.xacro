<?xml version="1.0"?>
<!-- The Rochester two-camera head (TR 259 §5, §6, §13), a macro anyone can mount -

       <xacro:include filename="PATH/TO/rochester_head.xacro"/>
       <xacro:rochester_head parent="tool0" prefix="">
         <origin xyz="0 0 0" rpy="${-pi / 2} 0 0"/>
       </xacro:rochester_head>

     `parent` is any link; the `origin` places the head's FLANGE frame in it. The head expects
     FLANGE's axes (TR 259 §3.3) - X right, Y down, Z along the head's view. On a REP-style
     `tool0` (T6-like - Z out of the flange, as the Puma's t6) that is rpy="-pi/2 0 0"; on a
     ROS-Industrial `flange` (X out of the flange, Z up) it is rpy="-pi/2 0 -pi/2" (so that
     the view, Z, is the flange's X). `prefix` goes in front of every link and joint name, so
     that two heads can share one robot. `config` defaults to this package's
     config/rochester_head.yaml, found next to this file, so the plain PyPI `xacro` (no ROS)
     can process a user's file anywhere.

     Parameters are mm and degrees in the YAML, converted here to SI.

     The report's per-eye chain is
       CamPos = Tr(0,NECK,0) . Tr(EYE_X,0,0) . Rx(phi) . Tr(0,ALT,0) . Ry(theta) . Tr(0,0,AZ).
     Tr(EYE_X,0,0) commutes with Rx(phi) (both act along or about X), so the tree puts the one
     shared `altitude` joint before the two eye offsets and still equals the report's chain
     (notes item 7). CamAxis (A8..A10) is rigid to FLANGE, so cam_axis_* hang off the neck. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- Evaluated once, when this file is included - xacro.load_yaml resolves a relative path
       against the file being processed, this one, wherever the including file is. -->
  <xacro:property name="rochester_head_default_config" lazy_eval="false"
                  value="${xacro.load_yaml('config/rochester_head.yaml')}"/>

  <xacro:macro name="rochester_head_inertial" params="mass size">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="${mass}"/>
      <inertia ixx="${mass * (size[1]**2 + size[2]**2) / 12.0}" ixy="0" ixz="0"
               iyy="${mass * (size[0]**2 + size[2]**2) / 12.0}" iyz="0"
               izz="${mass * (size[0]**2 + size[1]**2) / 12.0}"/>
    </inertial>
  </xacro:macro>

  <!-- A pure frame - explicitly massless, so that no tool invents an inertia for it. -->
  <xacro:macro name="rochester_head_frame" params="name">
    <link name="${name}">
      <inertial>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <mass value="0"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
      </inertial>
    </link>
  </xacro:macro>

  <xacro:macro name="rochester_head_limit" params="spec">
    <limit lower="${radians(spec['lower_deg'])}" upper="${radians(spec['upper_deg'])}"
           velocity="${radians(spec['velocity_deg_s'])}" effort="${spec['effort']}"/>
  </xacro:macro>

  <!-- One eye - its yaw axis on the platform, the azimuth joint, CamPos and its ROS frames. -->
  <xacro:macro name="rochester_eye" params="side eye_x config prefix">
    <xacro:property name="h" value="${config['head']}"/>
    <xacro:property name="ph" value="${config['physical']}"/>
    <xacro:property name="body" value="${[v / 1000.0 for v in ph['camera_body_mm']]}"/>
    <xacro:property name="lens_r" value="${ph['lens_radius_mm'] / 1000.0}"/>
    <xacro:property name="lens_l" value="${ph['lens_length_mm'] / 1000.0}"/>
    <!-- a calibrated head (puma_head.calibration) may give each eye its own AZ_OFFSET -->
    <xacro:property name="az"
                    value="${h.get('az_offset_' + side + '_mm', h['az_offset_mm']) / 1000.0}"/>
    <!-- A10 . A12 (Tr(EYE_X,0,0) . Tr(0,ALT,0)), after the shared altitude. -->
    <joint name="${prefix}yaw_axis_${side}_joint" type="fixed">
      <parent link="${prefix}head_platform"/>
      <child link="${prefix}yaw_axis_${side}"/>
      <origin xyz="${eye_x / 1000.0} ${h['alt_offset_mm'] / 1000.0} 0" rpy="0 0 0"/>
    </joint>
    <!-- yaw_axis_<side> - on the camera's yaw (azimuth) axis, which is its Y; axes as the
         platform's. -->
    <xacro:rochester_head_frame name="${prefix}yaw_axis_${side}"/>
    <!-- A13 - Rot_y(theta). Positive azimuth turns the optic axis toward +X (right). -->
    <joint name="${prefix}azimuth_${side}" type="revolute">
      <parent link="${prefix}yaw_axis_${side}"/>
      <child link="${prefix}eye_${side}"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 1 0"/>
      <xacro:rochester_head_limit spec="${config['joints']['azimuth_' + side]}"/>
    </joint>
    <!-- eye_<side> - the turning camera body, origin on the yaw axis. -->
    <link name="${prefix}eye_${side}">
      <visual>
        <origin xyz="0 0 ${az - lens_l - body[2] / 2}" rpy="0 0 0"/>
        <geometry><box size="${body[0]} ${body[1]} ${body[2]}"/></geometry>
        <material name="head_black"><color rgba="0.12 0.12 0.14 1"/></material>
      </visual>
      <visual>
        <origin xyz="0 0 ${az - lens_l / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${lens_r}" length="${lens_l}"/></geometry>
        <material name="lens_blue"><color rgba="0.15 0.35 0.75 1"/></material>
      </visual>
      <!-- collision - the lens as drawn; the body as drawn but for its top, which stops 2 mm
           below the platform's bar (whose bottom is at y = ALT/2 + 12 mm, the eye's y = ALT):
           drawn, the body reaches 4.45 mm into the bar and 1 mm into the plate, and every
           tool that does not read the SRDF (Drake, PyBullet's self-collision) found the eyes
           in contact with the platform at rest. So the box's top is 6.45 mm lower than the
           body's (43.55 of 50 mm tall, for the report's ALT_OFFSET); 2 mm, not 1, because
           PyBullet's cylinders are meshes with a 1 mm margin. A turn of the eye about its yaw
           axis (its Y) keeps the gap. -->
      <xacro:property name="body_top" value="${min(body[1] / 2, -h['alt_offset_mm'] / 2000.0 - 0.012 - 0.002)}"/>
      <collision>
        <origin xyz="0 ${(body_top - body[1] / 2) / 2} ${az - lens_l - body[2] / 2}" rpy="0 0 0"/>
        <geometry><box size="${body[0]} ${body_top + body[1] / 2} ${body[2]}"/></geometry>
      </collision>
      <collision>
        <origin xyz="0 0 ${az - lens_l / 2}" rpy="0 0 0"/>
        <geometry><cylinder radius="${lens_r}" length="${lens_l}"/></geometry>
      </collision>
      <xacro:rochester_head_inertial mass="${ph['camera_mass_kg']}" size="${body}"/>
    </link>
    <!-- A14 - Tr(0,0,AZ_OFFSET). -->
    <joint name="${prefix}nodal_${side}" type="fixed">
      <parent link="${prefix}eye_${side}"/>
      <child link="${prefix}cam_${side}"/>
      <origin xyz="0 0 ${az}" rpy="0 0 0"/>
    </joint>
    <!-- cam_<side> - CamPos. Origin at the lens's front principal point; Z along the optic
         axis, X right, Y down (TR 259 §4). The same axes as a ROS optical frame. -->
    <xacro:rochester_head_frame name="${prefix}cam_${side}"/>
    <!-- cam_<side>_optical_frame - the REP 103 name for the same pose (Z forward, X right,
         Y down), for ROS camera drivers and image_geometry. -->
    <joint name="${prefix}cam_${side}_optical_joint" type="fixed">
      <parent link="${prefix}cam_${side}"/>
      <child link="${prefix}cam_${side}_optical_frame"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
    </joint>
    <xacro:rochester_head_frame name="${prefix}cam_${side}_optical_frame"/>
    <!-- cam_<side>_link - REP 103's body frame at the same point, X forward (the optic axis),
         Y left, Z up. -->
    <joint name="${prefix}cam_${side}_link_joint" type="fixed">
      <parent link="${prefix}cam_${side}"/>
      <child link="${prefix}cam_${side}_link"/>
      <origin xyz="0 0 0" rpy="${pi / 2} ${-pi / 2} 0"/>
    </joint>
    <xacro:rochester_head_frame name="${prefix}cam_${side}_link"/>
  </xacro:macro>

  <!-- The head. `parent` - any link; the origin block places FLANGE in it; `prefix` - in front of
       every name; `config` - the loaded YAML (default the package's own). -->
  <xacro:macro name="rochester_head"
               params="parent *origin prefix:='' config:=${rochester_head_default_config}">
    <xacro:property name="h" value="${config['head']}"/>
    <xacro:property name="ph" value="${config['physical']}"/>
    <xacro:property name="lx" value="${h['left_offset_mm'] / 1000.0}"/>
    <xacro:property name="rx" value="${h['right_offset_mm'] / 1000.0}"/>
    <xacro:property name="ny" value="${h['neck_offset_mm'] / 1000.0}"/>
    <xacro:property name="ay" value="${h['alt_offset_mm'] / 1000.0}"/>
    <!-- the mount - the head's FLANGE frame in `parent` -->
    <joint name="${prefix}head_mount" type="fixed">
      <parent link="${parent}"/>
      <child link="${prefix}head_base"/>
      <xacro:insert_block name="origin"/>
    </joint>
    <!-- head_base - FLANGE's axes, where the head is bolted on. -->
    <xacro:rochester_head_frame name="${prefix}head_base"/>
    <!-- A9 - Tr(0,NECK_OFFSET,0). -->
    <joint name="${prefix}neck_joint" type="fixed">
      <parent link="${prefix}head_base"/>
      <child link="${prefix}neck"/>
      <origin xyz="0 ${ny} 0" rpy="0 0 0"/>
    </joint>
    <!-- neck - on the pitch (altitude) axis, which is its X; axes as FLANGE. Its bar runs from
         the head base up toward the pitch axis, behind the platform, and stops 3 mm short of
         the farthest the platform's plate and bar reach toward it (y = n0) within the altitude
         limits; no altitude brings the two together, so a tool that does not read the SRDF
         finds no contact. The platform's nearest plate edge is (yp, zp) in the pitch plane;
         turned by phi it reaches y = R cos(beta - |phi|). -->
    <xacro:property name="alt" value="${config['joints']['altitude']}"/>
    <xacro:property name="m" value="${radians(max(math.fabs(alt['lower_deg']), math.fabs(alt['upper_deg'])))}"/>
    <xacro:property name="yp" value="${ay + 0.036}"/>
    <xacro:property name="zp" value="0.035"/>
    <xacro:property name="beta" value="${math.atan2(zp, yp)}"/>
    <xacro:property name="n0" value="${max(math.hypot(yp, zp) * cos(max(0.0, beta - m)), ay / 2 * cos(min(m, pi)) + 0.012) + 0.003}"/>
    <link name="${prefix}neck">
      <visual>
        <origin xyz="${(lx + rx) / 2} ${(n0 - ny) / 2} -0.03" rpy="0 0 0"/>
        <geometry><box size="0.05 ${-ny - n0} 0.05"/></geometry>
        <material name="head_alu"><color rgba="0.75 0.76 0.78 1"/></material>
      </visual>
      <collision>
        <origin xyz="${(lx + rx) / 2} ${(n0 - ny) / 2} -0.03" rpy="0 0 0"/>
        <geometry><box size="0.05 ${-ny - n0} 0.05"/></geometry>
      </collision>
      <xacro:rochester_head_inertial mass="${ph['neck_mass_kg']}" size="${[0.05, -ny, 0.05]}"/>
    </link>
    <!-- A10 - Tr(LEFT_OFFSET,0,0) and Tr(RIGHT_OFFSET,0,0). CamAxis L and R - the last head
         points rigid to FLANGE; axes as FLANGE. -->
    <joint name="${prefix}cam_axis_left_joint" type="fixed">
      <parent link="${prefix}neck"/>
      <child link="${prefix}cam_axis_left"/>
      <origin xyz="${lx} 0 0" rpy="0 0 0"/>
    </joint>
    <xacro:rochester_head_frame name="${prefix}cam_axis_left"/>
    <joint name="${prefix}cam_axis_right_joint" type="fixed">
      <parent link="${prefix}neck"/>
      <child link="${prefix}cam_axis_right"/>
      <origin xyz="${rx} 0 0" rpy="0 0 0"/>
    </joint>
    <xacro:rochester_head_frame name="${prefix}cam_axis_right"/>
    <!-- A11 - Rot_x(phi), one altitude for both cameras. Positive altitude turns the optic axes
         toward -Y (up). -->
    <joint name="${prefix}altitude" type="revolute">
      <parent link="${prefix}neck"/>
      <child link="${prefix}head_platform"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <xacro:rochester_head_limit spec="${config['joints']['altitude']}"/>
    </joint>
    <!-- head_platform - the pitching platform, origin on the pitch axis; axes as FLANGE at
         altitude 0. -->
    <link name="${prefix}head_platform">
      <visual>
        <origin xyz="${(lx + rx) / 2} ${ay / 2} 0" rpy="0 ${pi / 2} 0"/>
        <geometry><cylinder radius="0.012" length="${rx - lx + 0.08}"/></geometry>
        <material name="head_alu"><color rgba="0.75 0.76 0.78 1"/></material>
      </visual>
      <visual>
        <origin xyz="${(lx + rx) / 2} ${ay + 0.03} 0" rpy="0 0 0"/>
        <geometry><box size="${rx - lx + 0.08} 0.012 0.07"/></geometry>
        <material name="head_alu"><color rgba="0.75 0.76 0.78 1"/></material>
      </visual>
      <collision>
        <origin xyz="${(lx + rx) / 2} ${ay / 2} 0" rpy="0 ${pi / 2} 0"/>
        <geometry><cylinder radius="0.012" length="${rx - lx + 0.08}"/></geometry>
      </collision>
      <collision>
        <origin xyz="${(lx + rx) / 2} ${ay + 0.03} 0" rpy="0 0 0"/>
        <geometry><box size="${rx - lx + 0.08} 0.012 0.07"/></geometry>
      </collision>
      <xacro:rochester_head_inertial mass="${ph['platform_mass_kg']}"
                                     size="${[rx - lx + 0.08, 0.04, 0.07]}"/>
    </link>
    <xacro:rochester_eye side="left" eye_x="${h['left_offset_mm']}" config="${config}"
                         prefix="${prefix}"/>
    <xacro:rochester_eye side="right" eye_x="${h['right_offset_mm']}" config="${config}"
                         prefix="${prefix}"/>
  </xacro:macro>
</robot>
