"""A UR5 arm carrying the Allegro hand: the arm-and-hand configuration that holds a box at its best attitude."""

from pathlib import Path

from handplan.review.report import write_outputs
from handplan.run.jobs import load_job
from handplan.run.planner import plan_job

HERE = Path(__file__).resolve().parent
OUT = HERE / "output" / "grasp_ur5_allegro"

result = plan_job(load_job(HERE / "jobs" / "ur5_allegro_box.yaml"))
arm = {j: round(v, 3) for j, v in result.q.items() if not j.startswith("joint_")}
print(f"{result.status}: arm joints {arm}")
for path in write_outputs(result, OUT):
    print(f"wrote {path}")
