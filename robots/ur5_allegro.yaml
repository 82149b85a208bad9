name: ur5_allegro
description: >
  Universal Robots UR5 (joint-limited variant, +-pi) on a fixed base carrying the Allegro right hand on
  its tool0 flange (5 mm adapter; palm base on the flange, fingers along tool0's z axis), composed by
  tools/compose.py into ur5_allegro.urdf. Same four fingers as allegro_right. Arm effort limits are
  the URDF's (150 N·m base/shoulder/elbow, 28 N·m wrists, as the UR5 datasheet); the hand's joints use
  the torques Wonik's v4 driver commands at most (0.2375 to 0.5625 N·m) instead of the URDF's 15 N·m placeholder (effort_sources says where each comes from).
urdf: ur5_allegro.urdf
base: fixed
# the table the arm is bolted to (its base link stands on z = 0): no moving link and no object below it
floor: 0.0
fingers:
  thumb: link_15.0_tip
  index: link_3.0_tip
  middle: link_7.0_tip
  ring: link_11.0_tip
tip_radius: 0.012
nominal_posture:
  shoulder_pan_joint: 0.0
  shoulder_lift_joint: -1.57
  elbow_joint: 1.57
  wrist_1_joint: -1.57
  wrist_2_joint: -1.57
  wrist_3_joint: 0.0
  joint_0.0: 0.0
  joint_1.0: 0.4
  joint_2.0: 0.5
  joint_3.0: 0.4
  joint_4.0: 0.0
  joint_5.0: 0.4
  joint_6.0: 0.5
  joint_7.0: 0.4
  joint_8.0: 0.0
  joint_9.0: 0.4
  joint_10.0: 0.5
  joint_11.0: 0.4
  joint_12.0: 1.0
  joint_13.0: 0.4
  joint_14.0: 0.4
  joint_15.0: 0.4
effort_limits:
  # [N·m] the torque Wonik's own v4 driver commands at most: the PWM clip of each joint / 1200 PWM per N·m
  joint_0.0: 0.3125   # index roll: PWM_LIMIT_ROLL 250 x 1.5 = 375
  joint_1.0: 0.5625   # index near: PWM_LIMIT_NEAR 450 x 1.5 = 675
  joint_2.0: 0.375    # index middle: PWM_LIMIT_MIDDLE 300 x 1.5 = 450
  joint_3.0: 0.2375   # index far: PWM_LIMIT_FAR 190 x 1.5 = 285
  joint_4.0: 0.3125   # middle finger, as the index
  joint_5.0: 0.5625
  joint_6.0: 0.375
  joint_7.0: 0.2375
  joint_8.0: 0.3125   # ring (Wonik's "pinky"), as the index
  joint_9.0: 0.5625
  joint_10.0: 0.375
  joint_11.0: 0.2375
  joint_12.0: 0.4375  # thumb roll: PWM_LIMIT_THUMB_ROLL 350 x 1.5 = 525
  joint_13.0: 0.3375  # thumb near: PWM_LIMIT_THUMB_NEAR 270 x 1.5 = 405
  joint_14.0: 0.225   # thumb middle: PWM_LIMIT_THUMB_MIDDLE 180 x 1.5 = 270
  joint_15.0: 0.225   # thumb far: PWM_LIMIT_THUMB_FAR 180 x 1.5 = 270
# where each effort limit comes from (docs/hands.md)
effort_sources:
  joint_*: 'Wonik Robotics'' official Allegro Hand v4 ROS driver (https://github.com/Wonikrobotics-git/allegro_hand_ros_v4,
    src/allegro_hand_driver/src/AllegroHandDrv.cpp, commit e4ef8c9): a v4 hand gets "_tau_cov_const = 1200.0;"
    ("constant to convert joint torque to pwm command", pwm = torque x 1200) and each joint''s PWM is clipped to
    its PWM_LIMIT_* ("#define PWM_LIMIT_ROLL 250.0*1.5", NEAR 450.0*1.5, MIDDLE 300.0*1.5, FAR 190.0*1.5, THUMB_ROLL
    350.0*1.5, THUMB_NEAR 270.0*1.5, THUMB_MIDDLE 180.0*1.5, THUMB_FAR 180.0*1.5), so the driver commands at most
    PWM_LIMIT / 1200 N·m per joint (0.2375 to 0.5625 N·m). Its velocity-saturation controller notes "maxTorque = 0.7
    N.m" (src/allegro_hand/src/allegro_hand_joint_velsat.cpp), the figure used before; no joint gets 0.7 N·m
    through the driver, so the clips are the honest limits. The URDF''s 15 N·m is a placeholder. The datasheet
    (User''s Manual v4.0, Technical Specifications) was not readable here'
  default: 'unverified: the URDF''s <limit effort> (150 N·m base, shoulder, elbow; 28 N·m wrists), the figures Universal
    Robots gives for the UR5; not checked against the datasheet here'
