# Kept for `quadcurr bench` alone: its start domain as a group of its own (a stage file also carries task and stop rules).
# Ω3 (paper §III): a 2 m × 2 m cylinder around the target, tilted up to 15°, any yaw,
# linear velocity in [-1, 1] m/s and angular velocity in [-1, 1] rad/s per axis.
position: {shape: cylinder, center: [0.0, 0.0, 1.0], radius: 2.0, height: 2.0}
roll_deg: [-15.0, 15.0]
pitch_deg: [-15.0, 15.0]
yaw_deg: [-180.0, 180.0]
linear_velocity: [-1.0, 1.0]
angular_velocity: [-1.0, 1.0]
