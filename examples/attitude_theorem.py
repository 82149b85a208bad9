"""The theorem without a hand: the best attitude of a grasp, checked against a sweep of attitudes."""

import numpy as np

from handplan import Grasp, contact_force_cost, optimal_attitude

# Four contacts on a 6 cm cube, in the object frame at its centre of mass [m], with the outward normals of
# the faces they lie on (+x, −x, −x, +y); 0.2 kg.
grasp = Grasp(
    [[0.03, 0.0, 0.01], [-0.03, 0.015, 0.02], [-0.03, -0.015, 0.02], [0.0, 0.03, 0.0]],
    normals=[[1, 0, 0], [-1, 0, 0], [-1, 0, 0], [0, 1, 0]],
    mass=0.2,
)
best = optimal_attitude(grasp)
print("gravity direction in O:", best.gravity_dir_O.round(4), " V* =", round(best.cost, 5), "N² = (mg)²/n")

rng = np.random.default_rng(0)
dirs = rng.normal(size=(10_000, 3))
costs = [contact_force_cost(grasp, d) for d in dirs]
print(
    f"least V over 10,000 random attitudes: {min(costs):.5f} N² (never below V*: {min(costs) >= best.cost})"
)

# The theorem lets forces pull. A fingertip cannot: here some would, so a real hand needs another attitude.
normal = -np.einsum("ij,ij->i", best.forces, grasp.normals)  # f_n = −f·n [N], < 0 means pulling
print(f"the theorem's forces push: {best.pushes} (normal forces {normal.round(4)} N)")
with_cones = optimal_attitude(grasp, mu=0.5)  # push-only fingers in friction cones of μ = 0.5
print(
    f"with μ = 0.5: gravity along {with_cones.gravity_dir_O.round(4)}, V = {with_cones.cost:.5f} N² "
    f"= {with_cones.cost / best.cost:.3f} V*"
)
