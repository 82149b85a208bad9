"""The Panda's parallel gripper pinches a box: the two-contact case, gravity in the plane of the pads."""

from pathlib import Path

import numpy as np

from handplan.review.report import write_outputs
from handplan.run.jobs import load_job
from handplan.run.planner import plan_job

HERE = Path(__file__).resolve().parent
OUT = HERE / "output" / "grasp_panda"

result = plan_job(load_job(HERE / "jobs" / "panda_pinch.yaml"))
f = np.asarray(result.forces_W)
print(
    f"{result.status}: pad forces {np.linalg.norm(f, axis=1).round(3)} N, arm joint 4 at "
    f"{result.torques['panda_joint4']:.2f} N·m"
)
for path in write_outputs(result, OUT):
    print(f"wrote {path}")
