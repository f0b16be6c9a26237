"""From a URDF and a system file to the local connection: local metrics, system configs, the LocomotionSystem, shipped models."""
