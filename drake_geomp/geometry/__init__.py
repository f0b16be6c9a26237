"""Mathematics of shape space, knowing nothing of plants or simulators: Lie groups, gaits, displacement integrals, coordinate changes."""
