# TriFinger finds grasps of a 6 cm, 50 g cube; its top face is freshly painted (forbidden).
hand: trifinger
object: {shape: box, size: [0.06, 0.06, 0.06], mass: 0.05}
friction: 1.0
forbidden:
  - {halfspace: {normal: [0, 0, 1], offset: 0.029}}     # the face z = +3 cm
search: {top: 5, seed: 0}
