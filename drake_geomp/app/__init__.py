"""The command line: argument parsing, command runs with their output folders, sweeps."""
