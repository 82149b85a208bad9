name: panda
description: >
  Franka Emika Panda arm with its parallel gripper on a fixed base (robots/panda.urdf adds the pad
  contact frames). The two fingers touch with flat rubber pads: each finger's frame is the centre of
  its pad's inner face, z axis along the pad's outward normal (towards the other pad), so the tip
  radius is 0 and the contact point is the frame's origin. panda_finger_joint2 mimics
  panda_finger_joint1 (JointInfo.mimic); the gap between the pads is the sum of the two joints.
  Arm effort limits are the URDF's (87 / 12 N·m, as Franka's FCI documentation gives them); the finger joints' 100 N is above the
  gripper's continuous grasp force of 70 N as recalled (unverified, effort_sources), which is used instead.
urdf: panda.urdf
base: fixed
# the table the arm is bolted to (its base link stands on z = 0): no moving link and no object below it
floor: 0.0
fingers:
  left: panda_leftfinger_pad
  right: panda_rightfinger_pad
tip_radius: 0.0
pad_normals:
  left: [0.0, 0.0, 1.0]
  right: [0.0, 0.0, 1.0]
nominal_posture:
  panda_joint1: 0.0
  panda_joint2: -0.3
  panda_joint3: 0.0
  panda_joint4: -2.2
  panda_joint5: 0.0
  panda_joint6: 2.0
  panda_joint7: 0.785
  panda_finger_joint1: 0.03
  panda_finger_joint2: 0.03
effort_limits:
  panda_finger_joint*: 70.0
# where each effort limit comes from (docs/hands.md)
effort_sources:
  panda_finger_joint*: 'unverified: 70 N per finger joint (the coupled pair, one motor, squeezes with up to 70 N) is
    recalled as the Franka Hand''s continuous grasp force (140 N maximum); the datasheet was not found here. The
    URDF says 100 N'
  default: 'the URDF''s <limit effort>, 87 N·m joints 1-4 and 12 N·m joints 5-7, as Franka''s FCI documentation, "Robot and
    interface specifications", table "Limits in Joint space" (https://frankaemika.github.io/docs/control_parameters.html;
    source https://github.com/frankaemika/docs, source/control-parameters-joint.csv, commit 03982aa): "{\tau_j}_{max},
    87, 87, 87, 87, 12, 12, 12, Nm"'
