name: trifinger
description: >
  TriFinger (edu): three 3-joint finger_edu fingers hanging from a fixed frame at 0/120/240 deg about
  the arena's vertical axis (z), composed by tools/compose.py into trifinger.urdf. The root link's
  origin is the arena centre on the floor (z = 0). Tip links are the centres of the 9.5 mm fingertip
  spheres (measured from finger_edu's lower_link.stl). The URDF's effort limit (1000) is a placeholder;
  0.36 N·m is used, below the platform's 0.396 N·m (effort_sources).
urdf: trifinger.urdf
base: fixed
fingers:
  finger0: finger0_finger_tip_link
  finger120: finger120_finger_tip_link
  finger240: finger240_finger_tip_link
tip_radius: 0.0095
# the arena floor (z = 0): no moving link and no object below it
floor: 0.0
# the initial finger position of the TriFinger cube environments, (0, 0.9, -2.0) rad on every finger
# (SimTriFingerCubeEnv._initial_finger_position; fingertips 11 cm above the floor): idle fingers wait there;
# at the zero posture they would hang 46.5 mm through the floor
nominal_posture:
  finger0_finger_base_to_upper_joint: 0.0
  finger0_finger_upper_to_middle_joint: 0.9
  finger0_finger_middle_to_lower_joint: -2.0
  finger120_finger_base_to_upper_joint: 0.0
  finger120_finger_upper_to_middle_joint: 0.9
  finger120_finger_middle_to_lower_joint: -2.0
  finger240_finger_base_to_upper_joint: 0.0
  finger240_finger_upper_to_middle_joint: 0.9
  finger240_finger_middle_to_lower_joint: -2.0
effort_limits:
  default: 0.36
# where each effort limit comes from (docs/hands.md)
effort_sources:
  default: '0.36 N·m, 9 % below the platform''s torque limit of +/- 0.396 N·m on every joint (MPI-IS, Real Robot
    Challenge 2021 documentation, "About the Robot Platform",
    https://people.tuebingen.mpg.de/felixwidmaier/rrc2021/submission_system/about_platform.html). The URDF''s 1000
    is a placeholder'
