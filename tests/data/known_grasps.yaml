# Known-feasible grasps of the registered hands, found by least squares on Pinocchio FK and
# checked by tests/test_hands.py: Drake FK puts each tip frame at p + r n (p, n the contact point and
# outward normal, r the hand's tip_radius; for the flat-pad panda also pad normal = -n) and Drake's
# signed distance finds no hand-object penetration. Boxes are centred on their frame O, size [m] along
# O's axes; poses are URDF-style xyz [m] + rpy [rad] (R = Rz Ry Rx); q in [rad] or [m] by joint name.
# allegro_right is floating: X_WB is the palm pose used (the spec's nominal palm pose).
trifinger:
  box: [0.06, 0.06, 0.06]
  X_WO:
    xyz: [0.0, 0.0, 0.0325]
    rpy: [0.0, 0.0, 0.0]
  contacts:
    finger0:
      p_O: [-0.03, 0, 0]
      n_O: [-1, 0, 0]
    finger120:
      p_O: [0.03, 0.015, 0]
      n_O: [1, 0, 0]
    finger240:
      p_O: [0.03, -0.015, 0]
      n_O: [1, 0, 0]
  q: {finger0_finger_base_to_upper_joint: -0.239611609, finger0_finger_upper_to_middle_joint: 0.681786545, finger0_finger_middle_to_lower_joint: -1.412876156,
    finger120_finger_base_to_upper_joint: -0.344452501, finger120_finger_upper_to_middle_joint: 0.646044411, finger120_finger_middle_to_lower_joint: -1.396237894,
    finger240_finger_base_to_upper_joint: -0.132017479, finger240_finger_upper_to_middle_joint: 0.646044411, finger240_finger_middle_to_lower_joint: -1.396237894}
panda:
  box: [0.04, 0.04, 0.1]
  X_WO:
    xyz: [0.5, 0.0, 0.25]
    rpy: [0.0, 0.0, 0.0]
  contacts:
    left:
      p_O: [0, -0.02, 0.02]
      n_O: [0, -1, 0]
    right:
      p_O: [0, 0.02, 0.02]
      n_O: [0, 1, 0]
  q: {panda_joint1: -0.000363849, panda_joint2: -0.071811724, panda_joint3: 0.000360738, panda_joint4: -2.311647509,
    panda_joint5: 3.2996e-05, panda_joint6: 2.23983579, panda_joint7: 0.785373657, panda_finger_joint1: 0.02002,
    panda_finger_joint2: 0.02002}
allegro_right:
  box: [0.05, 0.1, 0.06]
  X_WB:
    xyz: [0.0, 0.0, 0.25]
    rpy: [3.141592654, 0.0, 3.141592654]
  X_WO:
    xyz: [-0.099733577, 0.013167911, 0.22350591]
    rpy: [-3.043926468, 0.205126836, 3.088094384]
  contacts:
    thumb:
      p_O: [0, 0, -0.03]
      n_O: [0, 0, -1]
    index:
      p_O: [0, 0.035, 0.03]
      n_O: [0, 0, 1]
    middle:
      p_O: [0, 0, 0.03]
      n_O: [0, 0, 1]
    ring:
      p_O: [0, -0.035, 0.03]
      n_O: [0, 0, 1]
  q: {joint_0.0: -0.072227091, joint_1.0: 0.533113304, joint_2.0: 0.649346552, joint_3.0: 0.593215474, joint_4.0: 0.094013797,
    joint_5.0: 0.567617919, joint_6.0: 0.716052526, joint_7.0: 0.517206316, joint_8.0: 0.240246486, joint_9.0: 0.668584896,
    joint_10.0: 0.638514229, joint_11.0: 0.449358223, joint_12.0: 1.325643353, joint_13.0: 0.473468568, joint_14.0: 0.598796536,
    joint_15.0: 0.443579176}
ur5_allegro:
  box: [0.05, 0.1, 0.06]
  X_WO:
    xyz: [0.45, 0.1, 0.15]
    rpy: [-3.043926468, 0.205126836, 3.088094384]
  contacts:
    thumb:
      p_O: [0, 0, -0.03]
      n_O: [0, 0, -1]
    index:
      p_O: [0, 0.035, 0.03]
      n_O: [0, 0, 1]
    middle:
      p_O: [0, 0, 0.03]
      n_O: [0, 0, 1]
    ring:
      p_O: [0, -0.035, 0.03]
      n_O: [0, 0, 1]
  q: {shoulder_pan_joint: -0.040740018, shoulder_lift_joint: -1.364253056, elbow_joint: 1.746555334, wrist_1_joint: -1.953098604,
    wrist_2_joint: -1.570796327, wrist_3_joint: 1.530056309, joint_0.0: -0.072227091, joint_1.0: 0.533113304, joint_2.0: 0.649346552,
    joint_3.0: 0.593215474, joint_4.0: 0.094013797, joint_5.0: 0.567617919, joint_6.0: 0.716052526, joint_7.0: 0.517206316,
    joint_8.0: 0.240246486, joint_9.0: 0.668584896, joint_10.0: 0.638514229, joint_11.0: 0.449358223, joint_12.0: 1.325643353,
    joint_13.0: 0.473468568, joint_14.0: 0.598796536, joint_15.0: 0.443579176}
