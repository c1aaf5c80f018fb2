# Puma 761 arm preset: the Rochester lab's arm. Units: millimetres and degrees; the xacro macro
# converts them to SI. Frames and joint senses follow VAL (TR 259 §3; notes items 14-15).
#
# TR 259 §13.3 gives INIT = (650, 190.13, 975, 90, -90, 0) at JntAng = 0. That fixes only the
# sums a2 - a3 = 650 (chirality: notes item 15), d3 = 190.13 and d4 + flange = 975.
# ASSUMPTION: the split below (a3 = 0, d4 = 600, flange = 375) is ours, not the report's.
# INIT's point is 1187 mm from the shoulder, beyond a 560's 921 mm reach: a 700-series Puma.
name: puma761
kinematics:
  a2_mm: 650.0       # shoulder (J2) axis to elbow (J3) axis. From §13.3 INIT_X; a3 assumed 0.
  a3_mm: 0.0         # ASSUMPTION.
  d3_mm: 190.13      # shoulder offset along the J2 axis. §13.3 INIT_Y.
  d4_mm: 600.0       # ASSUMPTION: with flange_mm, sums to §13.3 INIT_Z = 975.
  flange_mm: 375.0   # ASSUMPTION: includes the head mount.
# ASSUMPTION: the 560's VAL joint limits and senses (see puma560.yaml); the 761 manual is not
# at hand.
joints:
  j1: {axis: z, sense: 1, lower_deg: -160.0, upper_deg: 160.0, velocity_deg_s: 150.0, effort: 400.0}
  j2: {axis: y, sense: 1, lower_deg: -225.0, upper_deg: 45.0, velocity_deg_s: 150.0, effort: 700.0}
  j3: {axis: y, sense: 1, lower_deg: -45.0, upper_deg: 225.0, velocity_deg_s: 150.0, effort: 350.0}
  j4: {axis: z, sense: 1, lower_deg: -110.0, upper_deg: 170.0, velocity_deg_s: 250.0, effort: 80.0}
  j5: {axis: y, sense: 1, lower_deg: -100.0, upper_deg: 100.0, velocity_deg_s: 250.0, effort: 60.0}
  j6: {axis: z, sense: 1, lower_deg: -266.0, upper_deg: 266.0, velocity_deg_s: 250.0, effort: 60.0}
# ASSUMPTION: plausible shapes and masses, scaled up from the 560.
physical:
  pedestal_height_mm: 900.0
  pedestal_radius_mm: 150.0
  column_radius_mm: 130.0
  upper_arm_width_mm: 170.0
  forearm_radius_mm: 70.0
  wrist_radius_mm: 60.0
  masses_kg: {link1: 60.0, link2: 70.0, link3: 25.0, link4: 3.0, link5: 1.5, link6: 0.5}
