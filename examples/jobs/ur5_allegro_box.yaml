# A UR5 arm carrying the Allegro hand holds a 5 x 10 x 6 cm box between thumb and three fingers.
hand: ur5_allegro
object: {shape: box, size: [0.05, 0.10, 0.06], mass: 0.15}
contacts:
  thumb: [0.0, 0.0, -0.03]
  index: [0.0, 0.035, 0.03]
  middle: [0.0, 0.0, 0.03]
  ring: [0.0, -0.035, 0.03]
friction: 0.8
