"""The theorem without a hand: the best attitude of a grasp, checked against a sweep of attitudes."""

import numpy as np

from handplan import Grasp, contact_force_cost, optimal_attitude

# Four contacts on a 6 cm cube, in the object frame at its centre of mass [m]; 0.2 kg.
grasp = Grasp([[0.03, 0.0, 0.01], [-0.03, 0.015, 0.02], [-0.03, -0.015, 0.02], [0.0, 0.03, 0.0]], mass=0.2)
best = optimal_attitude(grasp)
print("gravity direction in O:", best.gravity_dir.round(4), " V* =", round(best.cost, 5), "N² = (mg)²/n")

rng = np.random.default_rng(0)
dirs = rng.normal(size=(10_000, 3))
costs = [contact_force_cost(grasp, d) for d in dirs]
print(
    f"least V over 10,000 random attitudes: {min(costs):.5f} N² (never below V*: {min(costs) >= best.cost})"
)
