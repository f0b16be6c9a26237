"""Reports and analyses of gaits: displacement in the original and optimal frames, principal subspaces and flux capture."""
