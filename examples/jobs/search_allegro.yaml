# The Allegro hand (floating palm) finds grasps of a cup without touching its drinking edge.
# No contacts: the search chooses them (handplan search examples/jobs/search_allegro.yaml --out out/s).
hand: allegro_right
object: {shape: mesh, file: ../assets/cup.obj, mass: 0.15}   # 8 cm across, 9 cm tall, open top
friction: 0.8
fingers: [thumb, index, middle]
forbidden:
  - {halfspace: {normal: [0, 0, 1], offset: 0.075}}     # the top 15 mm: the rim a mouth touches
search: {top: 5, seed: 0}
