"""Figures (matplotlib) and Meshcat animations."""
