# Ω2 (paper §III): start anywhere in a cylinder of radius 2 m and height 2 m around T,
# roll and pitch in ±15°, any yaw; reach T at yaw 0.
domain:
  position: {shape: cylinder, center: [0.0, 0.0, 1.0], radius: 2.0, height: 2.0}
  roll_deg: [-15.0, 15.0]
  pitch_deg: [-15.0, 15.0]
  yaw_deg: [-180.0, 180.0]
task: {}
stop:
  max_timesteps: 5_000_000
