# No mismatch: the vehicle is exactly conf/vehicle, its motors as it models them (cf2x: instant,
# cf21: first-order), no latency, no force, no noise. A single number fixes a value, e.g.
# dynamics.thrust_scale=0.9 or dynamics.motor_tau_down_s=0.25.
name: nominal
mass_scale: [1.0, 1.0]
inertia_scale: [1.0, 1.0]      # per principal axis
thrust_scale: [1.0, 1.0]       # per motor, times the thrust curve
common_thrust_scale: [1.0, 1.0]  # per drone, all four motors alike (a battery)
torque_scale: [1.0, 1.0]       # per drone, times the torque-to-thrust ratio (each motor's torque follows its thrust)
motor_tau_up_s: null           # first-order rise time constant, s (absolute; 0: instant); null: the vehicle's
motor_tau_down_s: null         # fall time constant, s
latency_s: [0.0, 0.0]          # command → motors, rounded to 240 Hz physics steps
external_force_N: [0.0, 0.0]   # per world axis, at the centre of mass
observation_noise: {position_m: 0.0, attitude_rad: 0.0, velocity_mps: 0.0, rates_radps: 0.0}
spread: 1.0                    # 0: the model, 1: the ranges above; a stage may narrow them
nominal_share: 0.0             # of the drones drawn, those flying the model itself (noise still applies)
vertex_share: 0.0              # of the other drones, those with every value at an end of its range
