# Paper §VI: 8 s from starts in three regions around T, attitude and velocities as in Ω3.
name: robust
trials: 30            # in total, split evenly over the regions (10 each)
seconds: 8.0
target: {position: [0.0, 0.0, 1.0], yaw_deg: 0.0}
regions:
  A: {shape: cylinder, center: [0.0, 0.0, 1.0], radius: 1.5, height: 1.5}
  B: {shape: annulus, center: [0.0, 0.0, 1.0], inner_radius: 1.5, radius: 2.0, height: 2.0}
  C: {shape: cylinder, center: [0.0, 0.0, 1.0], radius: 2.0, height: 2.0}
start:                # Ω3's attitude and velocity ranges
  roll_deg: [-15.0, 15.0]
  pitch_deg: [-15.0, 15.0]
  yaw_deg: [-180.0, 180.0]
  linear_velocity: [-1.0, 1.0]
  angular_velocity: [-1.0, 1.0]
