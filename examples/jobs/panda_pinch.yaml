# The Panda's parallel gripper pinches a 4 x 4 x 10 cm box, 0.3 kg: the 3D two-contact case.
hand: panda
object: {shape: box, size: [0.04, 0.04, 0.10], mass: 0.3}
contacts:
  left: [0.0, -0.02, 0.02]
  right: [0.0, 0.02, 0.02]
friction: 0.8
