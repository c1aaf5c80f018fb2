# Puma 560 arm preset. Units: millimetres and degrees (the report's and VAL's units); the xacro
# macro converts them to SI. Frames and joint senses follow VAL (TR 259 §3; notes item 15).
#
# Zero pose (JntAng = 0): the arm is an "L". The upper arm points along LAB +X, the forearm
# points up (+Z), the shoulder offset is along +Y, the wrist is straight and the flange faces
# up. A real Puma is chiral: the forearm offset a3 points back toward the shoulder, so the wrist
# centre is at x = a2 - a3.
name: puma560
kinematics:
  a2_mm: 431.8       # shoulder (J2) axis to elbow (J3) axis. Craig, Intro. to Robotics, Puma 560.
  a3_mm: 20.32       # forearm offset between the J3 and J4 axes. Craig.
  d3_mm: 149.09      # shoulder offset along the J2 axis. Craig.
  d4_mm: 433.07      # elbow to wrist centre along the forearm. Craig.
  flange_mm: 56.25   # wrist centre to the T6 origin (mounting flange). Commonly cited; assumption.
# Sense of each joint: +1 means right-handed about the axis named in `axis`, at JntAng = 0.
# ASSUMPTION (notes item 15): VAL's READY (0,-90,90,0,0,0) stands the arm straight up, which
# fixes J2 and J3; J1, J4, J5, J6 right-handed as listed.
joints:
  j1: {axis: z, sense: 1, lower_deg: -160.0, upper_deg: 160.0, velocity_deg_s: 200.0, effort: 97.6}
  j2: {axis: y, sense: 1, lower_deg: -225.0, upper_deg: 45.0, velocity_deg_s: 200.0, effort: 186.4}
  j3: {axis: y, sense: 1, lower_deg: -45.0, upper_deg: 225.0, velocity_deg_s: 200.0, effort: 89.4}
  j4: {axis: z, sense: 1, lower_deg: -110.0, upper_deg: 170.0, velocity_deg_s: 300.0, effort: 24.2}
  j5: {axis: y, sense: 1, lower_deg: -100.0, upper_deg: 100.0, velocity_deg_s: 300.0, effort: 20.1}
  j6: {axis: z, sense: 1, lower_deg: -266.0, upper_deg: 266.0, velocity_deg_s: 300.0, effort: 21.3}
# Visual primitives and inertials. ASSUMPTION: plausible shapes; masses after Armstrong,
# Khatib & Burdick (1986) for the 560. They exist so that MuJoCo and dynamics tools load the
# model; nothing in TR 259 depends on them.
physical:
  pedestal_height_mm: 650.0    # floor to the shoulder; the pedestal is drawn below LAB's origin.
  pedestal_radius_mm: 90.0
  column_radius_mm: 80.0
  upper_arm_width_mm: 110.0
  forearm_radius_mm: 45.0
  wrist_radius_mm: 40.0
  masses_kg: {link1: 13.0, link2: 17.4, link3: 4.8, link4: 0.82, link5: 0.34, link6: 0.09}
