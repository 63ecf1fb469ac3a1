# Not in the paper: a warm-up before Ω1 that starts within 10 cm of the target at rest, so
# hovering is found before the ground's "sit still for +25 a step" optimum.
domain:
  position: {shape: cylinder, center: [0.0, 0.0, 1.0], radius: 0.1, height: 0.2}
task:                    # the global task with, for this stage only:
  out_of_bounds: truncate  # measured: terminating here too left policies that Ω2 training broke
stop:
  max_timesteps: 2_500_000
