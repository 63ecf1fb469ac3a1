"""The task as a gymnasium ``Env`` (one drone) and as an SB3 ``VecEnv`` (N drones)."""
