# The realistic spread of stock Crazyflie 2.1s around conf/vehicle/cf21.yaml, uniform, drawn per
# episode in training and per trial in evaluation: every published identification of a stock
# Crazyflie lies inside it, with a margin. Scales are relative to the vehicle (so this file
# means these numbers around cf21 only); motor time constants, latency and forces are absolute.
# - mass: 30.6 g (RAPTOR's Crazyflie), 31.9 g (drone-models cf2x_L250, with battery and a
#   positioning deck): ±10 % around 31.9 g, 28.7–35.1 g;
# - inertia: roll/pitch 9.42e-6 (RLtools' L2F) to 16.8e-6 kg m^2 (drone-models; Förster 2015
#   16.6e-6), yaw 17.5e-6 to 29.8e-6, each ±20 %: ×0.45–1.2 of cf21's, per axis;
# - thrust: one common error of ±7 % per drone (a battery after the firmware's voltage
#   compensation, a propeller batch) times ±5 % per motor (motor-to-motor spread, wear);
# - yaw torque-to-thrust ratio 0.004–0.008 m: L2F/RAPTOR 0.0047, drone-models 0.0054–0.0074,
#   the firmware's constants 0.0060 (after Förster): ×0.544–1.088 of cf21's 0.00735;
# - motors: rising 0.04–0.15 s (RAPTOR 55 ms, RLtools 72 ms, drone-models 136 ms, L2F 150 ms),
#   falling 0.08–0.30 s (drone-models 108 ms at hover, RAPTOR 249 ms: propellers coast down);
# - latency 0–20 ms: the policy runs onboard (IMU to motors ≈ 6 ms, RLtools' firmware notes);
# - a constant force up to 0.01 N per world axis (indoors: ~3 % of the weight);
# - observation noise of a motion-capture or Lighthouse estimate: 1 mm, 0.01 rad, 0.01 m/s,
#   0.01 rad/s.
name: realistic
mass_scale: [0.9, 1.1]
inertia_scale: [0.45, 1.2]
thrust_scale: [0.95, 1.05]
common_thrust_scale: [0.93, 1.07]
torque_scale: [0.5441538, 1.0883076]   # 0.004 / 0.00735086 … 0.008 / 0.00735086
motor_tau_up_s: [0.04, 0.15]
motor_tau_down_s: [0.08, 0.30]
latency_s: [0.0, 0.02]
external_force_N: [-0.01, 0.01]
observation_noise: {position_m: 0.001, attitude_rad: 0.01, velocity_mps: 0.01, rates_radps: 0.01}
spread: 1.0                    # 0: the model, 1: the ranges above; a stage may narrow them
nominal_share: 0.0             # of the drones drawn, those flying the model itself (noise still applies)
vertex_share: 0.0              # of the other drones, those with every value at an end of its range
