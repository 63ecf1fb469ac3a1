# Simulation settings shared by both backends (gym-pybullet-drones' defaults).
backend: vector      # vector (batched numba model, for training) | pybullet (the reference)
physics_hz: 240      # physics steps per second
control_hz: 30       # policy steps per second; physics_hz / control_hz substeps per action
damping: 0.04        # PyBullet's default linear and angular damping (k in dt·k·(1+|v|)·v)
ground: true         # a ground plane at z = 0
