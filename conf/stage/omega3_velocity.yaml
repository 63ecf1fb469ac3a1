# Ω3 (paper §III), the learning objective: Ω2 plus linear velocity in [-1, 1] m/s and
# angular velocity in [-1, 1] rad/s on every axis.
domain:
  position: {shape: cylinder, center: [0.0, 0.0, 1.0], radius: 2.0, height: 2.0}
  roll_deg: [-15.0, 15.0]
  pitch_deg: [-15.0, 15.0]
  yaw_deg: [-180.0, 180.0]
  linear_velocity: [-1.0, 1.0]
  angular_velocity: [-1.0, 1.0]
task: {}
stop:
  max_timesteps: 8_000_000
