# A stress set: training-randomization extremes all at once, uniform, drawn per episode in
# training and per trial in evaluation, set around conf/vehicle/cf2x.yaml (27 g, instant motors)
# before an identified Crazyflie existed here. No controller here meets the spec on it; the
# realistic spread of a stock Crazyflie 2.1 is conf/dynamics/realistic.yaml. Sources:
# - mass 27 g bare; 30.6–31.9 g flown with a battery and decks (L2F, RAPTOR, utiasDSL's measured
#   CF 2.1 builds): about −10 … +20 %; inertia as randomized in crazyflow: ±20 %;
# - thrust coefficient per motor ±10 % (crazyflow), which also covers a battery sagging from 4.2
#   to 3.7 V without voltage compensation and worn propellers; the yaw torque-to-thrust ratio
#   of the propellers (one draw per drone, each motor's torque following its thrust): published
#   torque-to-thrust ratios span 0.003–0.025 m, so km varies widely (±50 % here);
# - motor time constants: 37 ms (Molchanov et al. 2019), 55 ms rising / 249 ms falling (RAPTOR),
#   70–140 ms measured (utiasDSL drone-models), 150 ms (L2F): 30–150 ms rising, to 200 ms falling;
# - latency up to 40 ms (crazyflow's action delay; estimator and radio in practice);
# - a constant force up to ±0.04 N per axis (crazyflow), ≈ 15 % of the weight;
# - observation noise of the order of the Crazyflie's onboard state estimate (Kalman filter
#   with flow or Lighthouse decks): 2 mm, 0.02 rad, 0.02 m/s, 0.02 rad/s.
name: stress
mass_scale: [0.9, 1.2]
inertia_scale: [0.8, 1.2]
thrust_scale: [0.9, 1.1]
torque_scale: [0.5, 1.5]
motor_tau_up_s: [0.03, 0.15]
motor_tau_down_s: [0.03, 0.2]
latency_s: [0.0, 0.04]
external_force_N: [-0.04, 0.04]
observation_noise: {position_m: 0.002, attitude_rad: 0.02, velocity_mps: 0.02, rates_radps: 0.02}
spread: 1.0                    # 0: the model, 1: the ranges above; a stage may narrow them
nominal_share: 0.0             # of the drones drawn, those flying the model itself (noise still applies)
vertex_share: 0.0              # of the other drones, those with every value at an end of its range
