# The Panda's gripper finds pinches of a 4 x 4 x 10 cm box, only in its middle band (|z| <= 3 cm).
hand: panda
object: {shape: box, size: [0.04, 0.04, 0.10], mass: 0.3}
friction: 0.8
allowed:
  - {box: [[-0.05, -0.05, -0.03], [0.05, 0.05, 0.03]]}
search: {top: 5, seed: 0}
