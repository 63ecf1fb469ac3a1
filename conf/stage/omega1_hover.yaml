# Ω1 (paper §III): take off from the origin on the ground and hover at T = (0, 0, 1).
domain:
  position: {shape: point, center: [0.0, 0.0, 0.0]}
task:                    # the global task with, for this stage only:
  out_of_bounds: truncate  # measured: terminating here too left policies that Ω2 training broke
stop:
  max_timesteps: 3_000_000
  attempts: 3             # Ω1 is all or nothing (one start state): a fresh seed is a new chance
