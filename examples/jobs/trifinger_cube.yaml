# TriFinger: three finger_edu hold a 6 cm, 50 g cube above the arena floor.
hand: trifinger
object: {shape: box, size: [0.06, 0.06, 0.06], mass: 0.05}
contacts:
  finger0: [-0.03, 0.0, 0.0]
  finger120: [0.03, 0.015, 0.0]
  finger240: [0.03, -0.015, 0.0]
friction: 1.0
