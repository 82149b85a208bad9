# A UR5 arm carrying the Allegro hand finds grasps of a 5 x 10 x 6 cm box, touching only its two
# large faces (y = ±5 cm is a label not to be covered: forbidden) with thumb, index and middle.
hand: ur5_allegro
object: {shape: box, size: [0.05, 0.10, 0.06], mass: 0.15}
friction: 0.8
forbidden:
  - {halfspace: {normal: [0, 1, 0], offset: 0.049}}
  - {halfspace: {normal: [0, -1, 0], offset: 0.049}}
search: {top: 5, seed: 0}
