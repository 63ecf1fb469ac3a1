vehicle:
  name: cf21
  mass: 0.0319
  inertia:
  - 1.68e-05
  - 1.68e-05
  - 2.98e-05
  thrust:
    quadratic: 2.4582929831265485e-10
    linear: -5.382196214637237e-07
    constant: 0.0
  torque_to_thrust: 0.007350862856566459
  max_rpm: 23215.8
  motor_tau_up_s: 0.136
  motor_tau_down_s: 0.108
  gravity: 9.81
  motors:
  - x: 0.03253
    'y': -0.03253
    spin: -1
  - x: -0.03253
    'y': -0.03253
    spin: 1
  - x: -0.03253
    'y': 0.03253
    spin: -1
  - x: 0.03253
    'y': 0.03253
    spin: 1
  collision_box:
  - 0.092
  - 0.092
  - 0.029
sim:
  backend: vector
  physics_hz: 240
  control_hz: 30
  damping: 0.04
  ground: true
task:
  target:
    position:
    - 0.0
    - 0.0
    - 1.0
    yaw_deg: 0.0
  episode_s: 5.0
  max_tilt_deg: 15.0
  out_of_bounds: terminate
  tilt_limit: terminate
  reward_scale: 0.01
  action:
    scale: 0.2
    observers: null
  observation:
    kind: heading
    clip_position: 1.0
    position_scale: 1.0
    integral_gain: 0.0
    integral_limit: 0.1
    integral_zone: null
    action_history: 0
    rate_history: 0
    previous_action: null
    disturbance_tau: null
    attitude_filter_tau: null
    attitude_filter_rates: false
  reward:
    constant: 25.0
    target_weight: 20.0
    exploration_weight: 100.0
    stability_weight: 20.0
    angular_rate_weight: 18.0
    yaw_weight: 3.0
    exploration_away: 1.0
    exploration_inside: -0.2
    stability_bonus: 2.0
    delta_r: 0.025
    delta_h: 0.025
    height_bound: start
    delta_p: 0.025
    delta_a: 0.001
    angular_rate_term: delta
    action_rate_weight: 0.0
ppo:
  n_envs: 512
  n_steps: 32
  batch_size: 8192
  n_epochs: 10
  learning_rate: 0.0009627577997559938
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.1257
  ent_coef: 0.002671044162657764
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
  actor:
  - 64
  - 64
  critic:
  - 64
  - 64
  activation: tanh
  log_std_init: -1.4
  bounded_mean: true
  pin_hover: true
  torch_threads: 1
dynamics:
  name: nominal
  mass_scale:
  - 1.0
  - 1.0
  inertia_scale:
  - 1.0
  - 1.0
  thrust_scale:
  - 1.0
  - 1.0
  common_thrust_scale:
  - 1.0
  - 1.0
  torque_scale:
  - 1.0
  - 1.0
  motor_tau_up_s: null
  motor_tau_down_s: null
  latency_s:
  - 0.0
  - 0.0
  external_force_N:
  - 0.0
  - 0.0
  observation_noise:
    position_m: 0.0
    attitude_rad: 0.0
    velocity_mps: 0.0
    rates_radps: 0.0
  spread: 1.0
  nominal_share: 0.0
  vertex_share: 0.0
curriculum:
  stages:
    warmup:
      domain:
        position:
          shape: cylinder
          center:
          - 0.0
          - 0.0
          - 1.0
          radius: 0.1
          height: 0.2
      task:
        out_of_bounds: truncate
      stop:
        max_timesteps: 2500000
      enabled: true
    omega1:
      domain:
        position:
          shape: point
          center:
          - 0.0
          - 0.0
          - 0.0
      task:
        out_of_bounds: truncate
      stop:
        max_timesteps: 3000000
        attempts: 3
    omega2:
      domain:
        position:
          shape: cylinder
          center:
          - 0.0
          - 0.0
          - 1.0
          radius: 2.0
          height: 2.0
        roll_deg:
        - -15.0
        - 15.0
        pitch_deg:
        - -15.0
        - 15.0
        yaw_deg:
        - -180.0
        - 180.0
      task: {}
      stop:
        max_timesteps: 3000000
      autocurriculum:
        step: 0.1
        every: 100000
        phases:
        - - position
          - attitude
          - yaw
        growing_out_of_bounds: truncate
    omega3:
      domain:
        position:
          shape: cylinder
          center:
          - 0.0
          - 0.0
          - 1.0
          radius: 2.0
          height: 2.0
        roll_deg:
        - -15.0
        - 15.0
        pitch_deg:
        - -15.0
        - 15.0
        yaw_deg:
        - -180.0
        - 180.0
        linear_velocity:
        - -1.0
        - 1.0
        angular_velocity:
        - -1.0
        - 1.0
      task: {}
      stop:
        max_timesteps: 8000000
    onboard:
      domain:
        position:
          shape: cylinder
          center:
          - 0.0
          - 0.0
          - 1.0
          radius: 2.0
          height: 2.0
        roll_deg:
        - -15.0
        - 15.0
        pitch_deg:
        - -15.0
        - 15.0
        yaw_deg:
        - -180.0
        - 180.0
        linear_velocity:
        - -1.0
        - 1.0
        angular_velocity:
        - -1.0
        - 1.0
      task:
        observation:
          rate_history: 4
      stop:
        max_timesteps: 12000000
      dynamics:
        name: onboard
        mass_scale:
        - 1.0
        - 1.0
        inertia_scale:
        - 1.0
        - 1.0
        thrust_scale:
        - 1.0
        - 1.0
        common_thrust_scale:
        - 1.0
        - 1.0
        torque_scale:
        - 1.0
        - 1.0
        motor_tau_up_s: null
        motor_tau_down_s: null
        latency_s:
        - 0.0
        - 0.02
        external_force_N:
        - -0.01
        - 0.01
        observation_noise:
          position_m: 0.001
          attitude_rad: 0.01
          velocity_mps: 0.01
          rates_radps: 0.01
        spread: 1.0
        nominal_share: 0.2
        vertex_share: 0.0
      check_dynamics:
        model:
          name: nominal
          mass_scale:
          - 1.0
          - 1.0
          inertia_scale:
          - 1.0
          - 1.0
          thrust_scale:
          - 1.0
          - 1.0
          common_thrust_scale:
          - 1.0
          - 1.0
          torque_scale:
          - 1.0
          - 1.0
          motor_tau_up_s: null
          motor_tau_down_s: null
          latency_s:
          - 0.0
          - 0.0
          external_force_N:
          - 0.0
          - 0.0
          observation_noise:
            position_m: 0.0
            attitude_rad: 0.0
            velocity_mps: 0.0
            rates_radps: 0.0
          spread: 1.0
          nominal_share: 0.0
          vertex_share: 0.0
        onboard:
          name: onboard
          mass_scale:
          - 1.0
          - 1.0
          inertia_scale:
          - 1.0
          - 1.0
          thrust_scale:
          - 1.0
          - 1.0
          common_thrust_scale:
          - 1.0
          - 1.0
          torque_scale:
          - 1.0
          - 1.0
          motor_tau_up_s: null
          motor_tau_down_s: null
          latency_s:
          - 0.0
          - 0.02
          external_force_N:
          - -0.01
          - 0.01
          observation_noise:
            position_m: 0.001
            attitude_rad: 0.01
            velocity_mps: 0.01
            rates_radps: 0.01
          spread: 1.0
          nominal_share: 0.0
          vertex_share: 0.0
      autocurriculum:
        step: 0.1
        every: 100000
        phases: []
    realistic:
      domain:
        position:
          shape: cylinder
          center:
          - 0.0
          - 0.0
          - 1.0
          radius: 2.0
          height: 2.0
        roll_deg:
        - -15.0
        - 15.0
        pitch_deg:
        - -15.0
        - 15.0
        yaw_deg:
        - -180.0
        - 180.0
        linear_velocity:
        - -1.0
        - 1.0
        angular_velocity:
        - -1.0
        - 1.0
      task:
        observation:
          rate_history: 4
      stop:
        max_timesteps: 14000000
      dynamics:
        name: realistic
        mass_scale:
        - 0.9
        - 1.1
        inertia_scale:
        - 0.45
        - 1.2
        thrust_scale:
        - 0.95
        - 1.05
        common_thrust_scale:
        - 0.93
        - 1.07
        torque_scale:
        - 0.45
        - 1.0883076
        motor_tau_up_s:
        - 0.04
        - 0.15
        motor_tau_down_s:
        - 0.08
        - 0.3
        latency_s:
        - 0.0
        - 0.02
        external_force_N:
        - -0.01
        - 0.01
        observation_noise:
          position_m: 0.001
          attitude_rad: 0.01
          velocity_mps: 0.01
          rates_radps: 0.01
        spread: 1.0
        nominal_share: 0.2
        vertex_share: 0.0
      check_dynamics:
        model:
          name: nominal
          mass_scale:
          - 1.0
          - 1.0
          inertia_scale:
          - 1.0
          - 1.0
          thrust_scale:
          - 1.0
          - 1.0
          common_thrust_scale:
          - 1.0
          - 1.0
          torque_scale:
          - 1.0
          - 1.0
          motor_tau_up_s: null
          motor_tau_down_s: null
          latency_s:
          - 0.0
          - 0.0
          external_force_N:
          - 0.0
          - 0.0
          observation_noise:
            position_m: 0.0
            attitude_rad: 0.0
            velocity_mps: 0.0
            rates_radps: 0.0
          spread: 1.0
          nominal_share: 0.0
          vertex_share: 0.0
        realistic:
          name: realistic
          mass_scale:
          - 0.9
          - 1.1
          inertia_scale:
          - 0.45
          - 1.2
          thrust_scale:
          - 0.95
          - 1.05
          common_thrust_scale:
          - 0.93
          - 1.07
          torque_scale:
          - 0.5441538
          - 1.0883076
          motor_tau_up_s:
          - 0.04
          - 0.15
          motor_tau_down_s:
          - 0.08
          - 0.3
          latency_s:
          - 0.0
          - 0.02
          external_force_N:
          - -0.01
          - 0.01
          observation_noise:
            position_m: 0.001
            attitude_rad: 0.01
            velocity_mps: 0.01
            rates_radps: 0.01
          spread: 1.0
          nominal_share: 0.0
          vertex_share: 0.0
        weak_yaw:
          name: weak_yaw
          mass_scale:
          - 1.0
          - 1.0
          inertia_scale:
          - 1.0
          - 1.0
          thrust_scale:
          - 1.0
          - 1.0
          common_thrust_scale:
          - 1.0
          - 1.0
          torque_scale: 0.5441538
          motor_tau_up_s: null
          motor_tau_down_s: null
          latency_s:
          - 0.0
          - 0.0
          external_force_N:
          - 0.0
          - 0.0
          observation_noise:
            position_m: 0.0
            attitude_rad: 0.0
            velocity_mps: 0.0
            rates_radps: 0.0
          spread: 1.0
          nominal_share: 0.0
          vertex_share: 0.0
      autocurriculum:
        step: 0.1
        every: 100000
        phases: []
  name: crazyflie
  warmup: true
  task:
    action:
      observers:
        lift_tau: 0.3
        torque_tau: 0.3
        motor_tau: 0.15
    observation:
      integral_gain: 2.0
      integral_zone: 0.1
      integral_limit: 0.3
      action_history: 4
evaluation:
  scenario:
    name: robust
    trials: 30
    seconds: 8.0
    target:
      position:
      - 0.0
      - 0.0
      - 1.0
      yaw_deg: 0.0
    regions:
      A:
        shape: cylinder
        center:
        - 0.0
        - 0.0
        - 1.0
        radius: 1.5
        height: 1.5
      B:
        shape: annulus
        center:
        - 0.0
        - 0.0
        - 1.0
        inner_radius: 1.5
        radius: 2.0
        height: 2.0
      C:
        shape: cylinder
        center:
        - 0.0
        - 0.0
        - 1.0
        radius: 2.0
        height: 2.0
    start:
      roll_deg:
      - -15.0
      - 15.0
      pitch_deg:
      - -15.0
      - 15.0
      yaw_deg:
      - -180.0
      - 180.0
      linear_velocity:
      - -1.0
      - 1.0
      angular_velocity:
      - -1.0
      - 1.0
  enabled: false
  backend: pybullet
  workers: 2
seed: 4
resume: null
init_from: null
progress: false
mlflow:
  tracking_uri: null
  experiment: quadcurr
  enabled: false
objective:
  metric: samples_to_spec
  seeds: null
  aggregate: median
budget:
  stop:
    spec:
      every: 250000
      trials: 1024
      seconds: 8.0
      success_rate: 0.98
      keep_best: true
  checkpoint_every: 500000
