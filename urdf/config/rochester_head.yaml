# The Rochester two-camera head. TR 259 §13, from /u/brown/robot/include/*consts.h.
# Units: millimetres and degrees; the xacro macro converts them to SI.
# All offsets are in FLANGE axes (X right, Y down, Z along the head's view), TR 259 §3.3, §6:
#   CamPos = Tr(0,NECK,0) . Tr(EYE_X,0,0) . Rx(phi) . Tr(0,ALT,0) . Ry(theta) . Tr(0,0,AZ)
head:
  neck_offset_mm: -149.2    # NECK_OFFSET: pitch axis to tool axis (§13.1).
  left_offset_mm: -12.7     # LEFT_OFFSET: tool Z axis to left camera yaw axis (§13.1).
  right_offset_mm: 152.4    # RIGHT_OFFSET: tool Z axis to right camera yaw axis (§13.1).
  alt_offset_mm: -65.1      # ALT_OFFSET: cam axis to pitch (altitude) axis (§13.1).
  az_offset_mm: 34.9        # AZ_OFFSET: nodal point to yaw (azimuth) axis (§13.1).
# ASSUMPTION: the report gives no head joint limits; these are plausible for the lab's
# stepper-driven platform and are enforced wherever motion is commanded.
joints:
  altitude: {lower_deg: -60.0, upper_deg: 60.0, velocity_deg_s: 300.0, effort: 5.0}
  azimuth_left: {lower_deg: -60.0, upper_deg: 60.0, velocity_deg_s: 400.0, effort: 2.0}
  azimuth_right: {lower_deg: -60.0, upper_deg: 60.0, velocity_deg_s: 400.0, effort: 2.0}
# TR 259 §13.2: the camera constants, at the "standard focus distance" of 134 cm.
camera:
  f_px: 980.5               # CAM_F: effective focal length, in pixels.
  s: 1.289                  # CAM_S: pixel aspect ratio y/x.
  center_px: [255.0, 255.0] # PhysPixel shift (§11: x~ = x^ - 255, y~ = y^ - 255).
  image_size_px: [512, 512] # MaxVideo frame, width x height.
  x_pixels_per_degree: 17.75  # CAM_X_P_D, measured near the image centre (§13.2).
  y_pixels_per_degree: 22.79  # CAM_Y_P_D, measured near the image centre (§13.2).
# ASSUMPTION: plausible shapes and masses for the visuals and inertials.
physical:
  neck_mass_kg: 0.3                    # the neck bar, rigid to FLANGE
  platform_mass_kg: 1.2
  camera_mass_kg: 0.45
  camera_body_mm: [50.0, 50.0, 90.0]   # width, height, depth
  lens_radius_mm: 16.0
  lens_length_mm: 30.0
