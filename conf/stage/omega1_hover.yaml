# Ω1 (paper §III): take off from the origin on the ground and hover at T = (0, 0, 1).
domain:
  position: {shape: point, center: [0.0, 0.0, 0.0]}
task: {}                 # overrides of the global task settings for this stage only
stop:
  max_timesteps: 3_000_000
