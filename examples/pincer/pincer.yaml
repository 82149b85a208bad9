# A user's own hand: this spec and pincer.urdf (with meshes/) are all handplan needs.
# Load it with handplan.load_hand("examples/pincer/pincer.yaml") or `hand: <path>` in a job file.
name: pincer
description: Example two-finger pincer (docs/hands.md), 2 joints per finger, 10 mm tip spheres.
urdf: pincer.urdf              # relative to this file's folder
packages:
  pincer: .                    # package://pincer/... in the URDF resolves to this folder
base: fixed
mount:                         # the palm hangs 0.25 m above the table, fingers pointing down
  xyz: [0.0, 0.0, 0.25]
  rpy: [0.0, 0.0, 0.0]
fingers:                       # finger order is the order of contacts in a plan
  left: left_tip
  right: right_tip
tip_radius: 0.01               # [m], tip frames are the sphere centres
nominal_posture:               # [rad]; joints not listed default to 0 (clipped into their limits)
  left_proximal_joint: -0.3
  left_distal_joint: -0.4
  right_proximal_joint: -0.3
  right_distal_joint: -0.4
effort_limits:                 # [N·m]; overrides the URDF's <limit effort>
  default: 0.8
  left_proximal_joint: 1.5
  right_proximal_joint: 1.5
