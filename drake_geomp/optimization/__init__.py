"""Gait optimisation: reference gaits, objectives with analytic gradients, the MathematicalProgram rounds, interruption."""
