"""The robot-specific model builders of ``models/build_models.py``: Cassie, the space snake, the car."""

# What the generated files name as their generator.
GENERATED_BY = "models/build_models.py"
