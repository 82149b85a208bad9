"""The Allegro hand (floating palm) lifts a 6 cm cube with three fingers, friction μ = 0.8."""

from pathlib import Path

import handplan
from handplan.review.report import write_outputs

OUT = Path(__file__).resolve().parent / "output" / "grasp_allegro"

result = handplan.plan(
    "allegro_right",
    {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2},  # [m], [kg]; COM at the box centre
    {"thumb": [0.03, 0.0, 0.0], "index": [-0.03, 0.015, 0.0], "middle": [-0.03, -0.015, 0.0]},
    mu=0.8,
)
print(f"{result.status}: gravity along {result.gravity_dir_O} in O, cost {result.cost:.3f} N²")
for path in write_outputs(result, OUT):
    print(f"wrote {path}")
