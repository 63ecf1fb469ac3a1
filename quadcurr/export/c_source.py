"""The whole controller as one dependency-free C99 pair, ``quadcurr_policy.h`` / ``.c``.

float32 throughout, no dynamic allocation, weights as ``static const float`` arrays, and from
libm only ``sinf``, ``cosf``, ``tanhf``, ``atan2f`` and ``sqrtf`` (one FPU instruction on the
Crazyflie's STM32F405). The settings of this one policy are ``#define`` s, so the compiled code
has no branch the policy does not take. The code mirrors ``PolicyMemory.observe``,
``LearnedPolicy.__call__`` and, for a policy with one, ``MotorCorrection`` line for line.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.export.contract import CorrectionConstants, ExportContract, correction_constants
from quadcurr.task.observation import OBS_DIMS
from quadcurr.task.observers import low_pass_gain

HEADER_NAME = "quadcurr_policy.h"
SOURCE_NAME = "quadcurr_policy.c"
KBUILD_NAME = "Kbuild"  # so the export drops into the Crazyflie firmware's build as a folder (deploy/crazyflie)

_HEADER = """\
/* quadcurr_policy.h - a learned Crazyflie controller exported by quadcurr {version}.
 *
{facts}
 *
 * Call quadcurr_policy_reset() before every flight, then quadcurr_policy_step() at
 * QUADCURR_POLICY_CONTROL_HZ. C99, float32, no allocation; not reentrant for one state.
 */
#ifndef QUADCURR_POLICY_H
#define QUADCURR_POLICY_H

#define QUADCURR_POLICY_CONTROL_HZ {control_hz}
#define QUADCURR_POLICY_HOVER_RPM {hover_rpm}
#define QUADCURR_POLICY_RPM_MIN {rpm_min}
#define QUADCURR_POLICY_RPM_MAX {rpm_max}
#define QUADCURR_POLICY_VEHICLE "{vehicle}" /* the vehicle the thrust curve below is */
/* thrust per motor in N at rpm, as the policy was trained: max(0, Q rpm^2 + L rpm + C) */
#define QUADCURR_POLICY_THRUST_QUADRATIC {thrust_quadratic}
#define QUADCURR_POLICY_THRUST_LINEAR {thrust_linear}
#define QUADCURR_POLICY_THRUST_CONSTANT {thrust_constant}
#define QUADCURR_POLICY_THRUST_RISING_FROM {rising_from} /* RPM, where the curve starts to rise */
#define QUADCURR_POLICY_WEIGHT_BYTES {weight_bytes}
#define QUADCURR_POLICY_MULTIPLY_ADDS {multiply_adds}
#define QUADCURR_POLICY_MOTOR_CORRECTION {observers} /* 1: RPM_MIN..RPM_MAX is all the motors can do */
#define QUADCURR_POLICY_ACTION_HISTORY {action_history} /* actions kept in previous_action */
#define QUADCURR_POLICY_RATE_HISTORY {rate_history} /* observed angular velocities kept in previous_rates */

/* What the controller carries from one step to the next (zeros after a reset). */
typedef struct {{
  float integral[4];        /* x, y, z (world), yaw error, integrated */
  float integrated_for[3];  /* the target position of the last step (m, world), */
  float integrating;        /* 1 once a step has been taken since the reset */
  float previous_action[4 * QUADCURR_POLICY_ACTION_HISTORY]; /* the last actions in [-1, 1], the newest first */
  float previous_rates[3 * QUADCURR_POLICY_RATE_HISTORY]; /* the angular velocities observed at the last steps, the newest first */
  float disturbance[3];     /* the disturbance observer: its estimate (m/s^2, world), */
  float previous_velocity[3];     /* the velocity it last saw, */
  float expected_acceleration[3]; /* what the last RPMs should give on the model, */
  float stepped;                  /* 1 once a step has been taken since the reset */
  float attitude[3];        /* the attitude filter: roll, pitch, yaw as observed (rad), */
  float attitude_rates[3];  /* the angular velocity it last saw (rad/s, world), */
  float filtering;          /* 1 once it has a measurement since the reset */
  /* The motor correction (QUADCURR_POLICY_MOTOR_CORRECTION; unused otherwise): its estimates */
  float lift;                  /* along body z (m/s^2), */
  float horizontal[2];         /* world x, y (m/s^2), */
  float torque[3];             /* body angular acceleration (rad/s^2); what it saw and expected: */
  float modelled_torque[3];    /* the lagging motors' modelled torques (N m, body), */
  float observed_velocity[3];  /* velocity, */
  float observed_body_z[3];    /* body z axis (world), */
  float expected_linear[3];    /* the acceleration the corrected RPMs should give, */
  float observed_rates[3];     /* body rates, */
  float expected_angular[3];   /* the angular acceleration they should give, */
  float corrected;             /* 1 once corrected RPMs have been commanded since the reset */
}} quadcurr_policy_state_t;

void quadcurr_policy_reset(quadcurr_policy_state_t *memory);

/* state: x y z, roll pitch yaw, vx vy vz, wx wy wz (SI, world frame; see above);
 * target: x y z yaw; rpm_out: the four motors' speeds in RPM, motor order above. */
void quadcurr_policy_step(quadcurr_policy_state_t *memory, const float state[12], const float target[4],
                          float rpm_out[4]);

/* thrust per motor in N at a motor speed in RPM, through the curve above */
static inline float quadcurr_policy_thrust(float rpm) {{
  const float thrust = (QUADCURR_POLICY_THRUST_QUADRATIC * rpm + QUADCURR_POLICY_THRUST_LINEAR) * rpm +
                       QUADCURR_POLICY_THRUST_CONSTANT;
  return thrust > 0.0f ? thrust : 0.0f;
}}

#endif /* QUADCURR_POLICY_H */
"""

_SOURCE = """\
/* quadcurr_policy.c - generated by quadcurr {version}; see quadcurr_policy.h. */
#include "quadcurr_policy.h"

#include <math.h>

#define HEADING_FRAME {heading}
#define CLIP {clip} /* saturate the position error at CLIP_POSITION */
#define CLIP_POSITION {clip_position} /* m */
#define POSITION_SCALE {position_scale}
#define INTEGRAL {integral}
#define INTEGRAL_GAIN {integral_gain}
#define INTEGRAL_LIMIT {integral_limit}
#define ZONE {zone} /* integrate only within INTEGRAL_ZONE of the target */
#define INTEGRAL_ZONE {integral_zone} /* m */
#define PREVIOUS_ACTION {previous_action}
#define PREVIOUS_RATES {previous_rates}
#define OBSERVED_RATES {observed_rates} /* where the observation holds the angular velocity */
#define DISTURBANCE {disturbance}
#define DISTURBANCE_GAIN {disturbance_gain} /* dt / tau */
#define ATTITUDE_FILTER {attitude_filter}
#define ATTITUDE_GAIN {attitude_gain} /* dt / tau */
#define ATTITUDE_RATES {attitude_rates} /* predict with the angular velocity (a complementary filter) */
#define GRAVITY {gravity}
#define BOUNDED_MEAN {bounded_mean}
#define ACTION_SCALE {action_scale}
#define CONTROL_DT {control_dt}
#define MAX_RPM {max_rpm}
#define WIDEST {widest}
#define OBSERVERS QUADCURR_POLICY_MOTOR_CORRECTION
#define LIFT {lift}
#define HORIZONTAL {horizontal} /* shift the target against a horizontal force */
#define TORQUE {torque}
#define MOTOR_LAG {motor_lag}
#define LIFT_GAIN {lift_gain}
#define LIFT_LIMIT {lift_limit}
#define TORQUE_GAIN {torque_gain}
#define TORQUE_LIMIT {torque_limit}
#define MOTOR_DECAY {motor_decay}
#define MOTOR_MEAN {motor_mean}
#define STIFFNESS {stiffness}
#define VEHICLE_MASS {mass}
#define VEHICLE_GRAVITY {vehicle_gravity}

{weights}
{correction_arrays}

static float clampf(float x, float low, float high) {{ return x < low ? low : (x > high ? high : x); }}

#if OBSERVERS
/* the motor speed (on the curve's rising side) that gives thrust N: quadcurr_policy_thrust inverted */
static float rpm_for_thrust(float thrust) {{
  const float q = QUADCURR_POLICY_THRUST_QUADRATIC, l = QUADCURR_POLICY_THRUST_LINEAR;
  float discriminant = l * l - 4.0f * q * (QUADCURR_POLICY_THRUST_CONSTANT - thrust);
  discriminant = discriminant > 0.0f ? discriminant : 0.0f;
  const float rpm = (sqrtf(discriminant) - l) / (2.0f * q);
  return rpm > QUADCURR_POLICY_THRUST_RISING_FROM ? rpm : QUADCURR_POLICY_THRUST_RISING_FROM;
}}
#endif

/* the angle wrapped to [-pi, pi] */
static float wrapf(float angle) {{ return atan2f(sinf(angle), cosf(angle)); }}

#define ACTIVATION(x) ({activation})

/* out = W in + b, W row-major (rows x cols) */
static void dense(const float *w, const float *b, const float *in, int rows, int cols, float *out) {{
  for (int r = 0; r < rows; ++r) {{
    float sum = b[r];
    for (int c = 0; c < cols; ++c) sum += w[r * cols + c] * in[c];
    out[r] = sum;
  }}
}}

#if OBSERVERS
/* body to world, row-major: R = Rz(yaw) Ry(pitch) Rx(roll) */
static void body_rotation(const float euler[3], float r[9]) {{
  const float cr = cosf(euler[0]), sr = sinf(euler[0]), cp = cosf(euler[1]), sp = sinf(euler[1]);
  const float cy = cosf(euler[2]), sy = sinf(euler[2]);
  r[0] = cy * cp;
  r[1] = cy * sp * sr - sy * cr;
  r[2] = cy * sp * cr + sy * sr;
  r[3] = sy * cp;
  r[4] = sy * sp * sr + cy * cr;
  r[5] = sy * sp * cr - cy * sr;
  r[6] = -sp;
  r[7] = cp * sr;
  r[8] = cp * cr;
}}
#endif

#if ATTITUDE_RATES
/* roll, pitch, yaw rates at attitude euler for the world angular velocity w (R = Rz Ry Rx) */
static void euler_rates(const float euler[3], const float w[3], float out[3]) {{
  const float cy = cosf(euler[2]), sy = sinf(euler[2]);
  out[0] = (cy * w[0] + sy * w[1]) / cosf(euler[1]);
  out[1] = cy * w[1] - sy * w[0];
  out[2] = w[2] + out[0] * sinf(euler[1]);
}}
#endif

#if HEADING_FRAME
/* a world vector in the frame turned by yaw about z */
static void heading(const float v[3], float c, float s, float out[3]) {{
  out[0] = c * v[0] + s * v[1];
  out[1] = -s * v[0] + c * v[1];
  out[2] = v[2];
}}
#endif

void quadcurr_policy_reset(quadcurr_policy_state_t *memory) {{
  const quadcurr_policy_state_t zeros = {{0}};
  *memory = zeros;
}}

void quadcurr_policy_step(quadcurr_policy_state_t *memory, const float state[12], const float target[4],
                          float rpm_out[4]) {{
  static float buffer_a[WIDEST], buffer_b[WIDEST];
  float *obs = buffer_a;
  float goal[4] = {{target[0], target[1], target[2], target[3]}};
#if OBSERVERS
  float rotation[9], body_rates[3];
  body_rotation(&state[3], rotation);
  for (int i = 0; i < 3; ++i) body_rates[i] = rotation[i] * state[9] + rotation[3 + i] * state[10] + rotation[6 + i] * state[11];
  if (memory->corrected > 0.5f) {{ /* what the last corrected RPMs did, against what they should have */
#if LIFT /* (HORIZONTAL needs LIFT) */
    float residual[3];
    for (int i = 0; i < 3; ++i)
      residual[i] = (state[6 + i] - memory->observed_velocity[i]) / CONTROL_DT - memory->expected_linear[i];
    const float along = residual[0] * memory->observed_body_z[0] + residual[1] * memory->observed_body_z[1] +
                        residual[2] * memory->observed_body_z[2];
    memory->lift = clampf(memory->lift + LIFT_GAIN * (along - memory->lift), -LIFT_LIMIT, LIFT_LIMIT);
#endif
#if HORIZONTAL
    for (int i = 0; i < 2; ++i)
      memory->horizontal[i] = clampf(memory->horizontal[i] + LIFT_GAIN * (residual[i] - memory->horizontal[i]), -LIFT_LIMIT, LIFT_LIMIT);
#endif
#if TORQUE
    for (int i = 0; i < 3; ++i) {{
      const float angular = (body_rates[i] - memory->observed_rates[i]) / CONTROL_DT - memory->expected_angular[i];
      memory->torque[i] = clampf(memory->torque[i] + TORQUE_GAIN * (angular - memory->torque[i]), -TORQUE_LIMIT, TORQUE_LIMIT);
    }}
#endif
  }}
#if HORIZONTAL
  for (int i = 0; i < 2; ++i) goal[i] -= memory->horizontal[i] / STIFFNESS; /* lean into the force */
#endif
#endif
  float seen[12]; /* the state as the policy observes it */
  for (int i = 0; i < 12; ++i) seen[i] = state[i];
#if ATTITUDE_FILTER /* roll, pitch, yaw filtered, from the first measurement after a reset */
  float predicted[3] = {{memory->attitude[0], memory->attitude[1], memory->attitude[2]}};
#if ATTITUDE_RATES /* turned by the trapezoid of the last and the current angular velocity */
  float before[3], now[3];
  euler_rates(memory->attitude, memory->attitude_rates, before);
  euler_rates(memory->attitude, &state[9], now);
  for (int i = 0; i < 3; ++i) {{
    predicted[i] += 0.5f * CONTROL_DT * (before[i] + now[i]);
    memory->attitude_rates[i] = state[9 + i];
  }}
#endif
  for (int i = 0; i < 3; ++i) {{
    const float measured = state[3 + i];
    memory->attitude[i] =
        wrapf(memory->filtering > 0.5f ? predicted[i] + ATTITUDE_GAIN * wrapf(measured - predicted[i]) : measured);
    seen[3 + i] = memory->attitude[i];
  }}
  memory->filtering = 1.0f;
#endif
  float error[3];
  float length = 0.0f;
  for (int i = 0; i < 3; ++i) {{
    error[i] = seen[i] - goal[i];
    length += error[i] * error[i];
  }}
  length = sqrtf(length);
#if CLIP
  if (length > CLIP_POSITION) {{
    for (int i = 0; i < 3; ++i) error[i] *= CLIP_POSITION / length;
    length = CLIP_POSITION;
  }}
#endif
  const float yaw = seen[5];
  const float yaw_error = wrapf(yaw - goal[3]);
  float scaled[3];
  for (int i = 0; i < 3; ++i) scaled[i] = POSITION_SCALE * error[i];
  int n = 0;
#if HEADING_FRAME
  const float c = cosf(yaw), s = sinf(yaw);
  heading(scaled, c, s, obs);
  obs[3] = seen[3];
  obs[4] = seen[4];
  obs[5] = sinf(yaw_error);
  obs[6] = cosf(yaw_error);
  heading(&seen[6], c, s, &obs[7]);
  heading(&seen[9], c, s, &obs[10]);
  n = 13;
#else
  for (int i = 0; i < 3; ++i) obs[i] = scaled[i];
  obs[3] = seen[3];
  obs[4] = seen[4];
  obs[5] = yaw_error;
  for (int i = 6; i < 12; ++i) obs[i] = seen[i];
  n = 12;
#endif
#if INTEGRAL
  {{
    const float integrand[4] = {{error[0], error[1], error[2], yaw_error}};
#if ZONE
    const float inside = length < INTEGRAL_ZONE ? 1.0f : 0.0f; /* far away the integral holds */
    float jump = 0.0f;
    for (int i = 0; i < 3; ++i) jump += (goal[i] - memory->integrated_for[i]) * (goal[i] - memory->integrated_for[i]);
    if (memory->integrating > 0.5f && sqrtf(jump) > INTEGRAL_ZONE) /* a new target: a new approach */
      for (int i = 0; i < 4; ++i) memory->integral[i] = 0.0f;
    for (int i = 0; i < 3; ++i) memory->integrated_for[i] = goal[i];
    memory->integrating = 1.0f;
#else
    const float inside = 1.0f;
#endif
    for (int i = 0; i < 4; ++i)
      memory->integral[i] = clampf(memory->integral[i] + inside * integrand[i] * CONTROL_DT, -INTEGRAL_LIMIT, INTEGRAL_LIMIT);
#if HEADING_FRAME
    heading(memory->integral, c, s, &obs[n]);
#else
    for (int i = 0; i < 3; ++i) obs[n + i] = memory->integral[i];
#endif
    obs[n + 3] = memory->integral[3];
    for (int i = 0; i < 4; ++i) obs[n + i] *= INTEGRAL_GAIN;
    n += 4;
  }}
#endif
#if PREVIOUS_ACTION
  for (int i = 0; i < 4 * QUADCURR_POLICY_ACTION_HISTORY; ++i) obs[n + i] = memory->previous_action[i];
  n += 4 * QUADCURR_POLICY_ACTION_HISTORY;
#endif
#if PREVIOUS_RATES /* the steps before this one; then this step's enter, the oldest drop */
  for (int i = 0; i < 3 * QUADCURR_POLICY_RATE_HISTORY; ++i) obs[n + i] = memory->previous_rates[i];
  n += 3 * QUADCURR_POLICY_RATE_HISTORY;
  for (int i = 3 * QUADCURR_POLICY_RATE_HISTORY - 1; i >= 3; --i) memory->previous_rates[i] = memory->previous_rates[i - 3];
  for (int i = 0; i < 3; ++i) memory->previous_rates[i] = obs[OBSERVED_RATES + i];
#endif
#if DISTURBANCE
  float body_z[3]; /* where this step's thrust will point, R = Rz(yaw) Ry(pitch) Rx(roll) */
  {{
    const float cr = cosf(seen[3]), sr = sinf(seen[3]), cp = cosf(seen[4]), sp = sinf(seen[4]);
    const float cy = cosf(yaw), sy = sinf(yaw);
    body_z[0] = cy * sp * cr + sy * sr;
    body_z[1] = sy * sp * cr - cy * sr;
    body_z[2] = cp * cr;
    float observed[3];
    for (int i = 0; i < 3; ++i) {{
      const float residual = (seen[6 + i] - memory->previous_velocity[i]) / CONTROL_DT - memory->expected_acceleration[i];
      memory->disturbance[i] += memory->stepped * DISTURBANCE_GAIN * (residual - memory->disturbance[i]);
      memory->previous_velocity[i] = seen[6 + i];
      observed[i] = memory->disturbance[i] / GRAVITY;
    }}
#if HEADING_FRAME
    heading(observed, c, s, &obs[n]);
#else
    for (int i = 0; i < 3; ++i) obs[n + i] = observed[i];
#endif
    n += 3;
  }}
#endif
  (void)n; /* n is now the observation size */
  (void)length;
{layers}
#if QUADCURR_POLICY_ACTION_HISTORY > 1
  for (int i = 4 * QUADCURR_POLICY_ACTION_HISTORY - 1; i >= 4; --i) memory->previous_action[i] = memory->previous_action[i - 4];
#endif
  for (int i = 0; i < 4; ++i) {{
#if BOUNDED_MEAN
    const float action = clampf(tanhf(out[i]), -1.0f, 1.0f);
#else
    const float action = clampf(out[i], -1.0f, 1.0f);
#endif
    memory->previous_action[i] = action;
    rpm_out[i] = clampf(QUADCURR_POLICY_HOVER_RPM * (1.0f + ACTION_SCALE * action), 0.0f, MAX_RPM);
  }}
#if DISTURBANCE
  float mean_square = 0.0f;
  for (int i = 0; i < 4; ++i) {{
    const float ratio = rpm_out[i] / QUADCURR_POLICY_HOVER_RPM;
    mean_square += 0.25f * ratio * ratio;
  }}
  for (int i = 0; i < 3; ++i) memory->expected_acceleration[i] = GRAVITY * mean_square * body_z[i];
  memory->expected_acceleration[2] -= GRAVITY;
  memory->stepped = 1.0f;
#endif
#if OBSERVERS
  {{ /* the motor correction: the collective thrust and body torques the estimates say are missing */
    float wrench[4] = {{0.0f, 0.0f, 0.0f, 0.0f}}; /* thrust (N), torques (N m, body) */
    for (int c = 0; c < 4; ++c) {{
      const float thrust = quadcurr_policy_thrust(rpm_out[c]);
      for (int r = 0; r < 4; ++r) wrench[r] += MIXER[4 * r + c] * thrust;
    }}
#if LIFT
    wrench[0] -= VEHICLE_MASS * memory->lift;
#endif
#if TORQUE
    for (int i = 0; i < 3; ++i) wrench[1 + i] -= INERTIA[i] * memory->torque[i];
#endif
    float thrusts[4], total = 0.0f;
    for (int r = 0; r < 4; ++r) {{
      float force = 0.0f;
      for (int c = 0; c < 4; ++c) force += UNMIX[4 * r + c] * wrench[c];
      rpm_out[r] = clampf(rpm_for_thrust(force), 0.0f, MAX_RPM);
      thrusts[r] = quadcurr_policy_thrust(rpm_out[r]);
      total += thrusts[r];
    }}
    for (int i = 0; i < 3; ++i) {{ /* what they should do, checked at the next step */
      memory->observed_velocity[i] = state[6 + i];
      memory->observed_body_z[i] = rotation[3 * i + 2];
      memory->expected_linear[i] = total / VEHICLE_MASS * rotation[3 * i + 2];
      memory->observed_rates[i] = body_rates[i];
      float torque = 0.0f;
      for (int c = 0; c < 4; ++c) torque += MIXER[4 * (i + 1) + c] * thrusts[c];
#if MOTOR_LAG /* the mean over the coming step of a first-order lag towards it */
      const float start = memory->modelled_torque[i];
      memory->modelled_torque[i] = torque + (start - torque) * MOTOR_DECAY;
      torque += (start - torque) * MOTOR_MEAN;
#endif
      memory->expected_angular[i] = torque / INERTIA[i];
    }}
    memory->expected_linear[2] -= VEHICLE_GRAVITY;
    memory->corrected = 1.0f;
  }}
#endif
}}
"""


def _float(value: float) -> str:
    return f"{float(np.float32(value)):.9e}f"


def _array(name: str, values: np.ndarray) -> str:
    flat = np.asarray(values, dtype=np.float32).ravel()
    rows = (", ".join(_float(v) for v in flat[i : i + 6]) for i in range(0, len(flat), 6))
    return f"static const float {name}[{len(flat)}] = {{\n  " + ",\n  ".join(rows) + "\n};"


def _layer_calls(shapes: Iterable[tuple[int, int]]) -> str:
    """The forward pass: dense layers ping-ponging between the two buffers."""
    shapes = list(shapes)
    lines = []
    source, target = "buffer_a", "buffer_b"
    for i, (rows, cols) in enumerate(shapes):
        lines.append(f"  dense(W{i}, B{i}, {source}, {rows}, {cols}, {target});")
        if i < len(shapes) - 1:
            lines.append(f"  for (int i = 0; i < {rows}; ++i) {target}[i] = ACTIVATION({target}[i]);")
        source, target = target, source
    lines.append(f"  const float *out = {source};")
    return "\n".join(lines)


def _correction_defines(c: CorrectionConstants | None) -> dict[str, str | int]:
    """The motor correction's switches, constants and model arrays (all off without one)."""
    if c is None:
        names = ("lift_gain", "lift_limit", "torque_gain", "torque_limit", "motor_decay", "motor_mean", "stiffness")
        return {"lift": 0, "horizontal": 0, "torque": 0, "motor_lag": 0, "correction_arrays": ""} | {
            name: _float(0.0) for name in (*names, "mass", "vehicle_gravity")
        }
    arrays = [
        "/* the motor correction's model: (thrust, torques) = MIXER . per-motor thrusts, and back */",
        _array("MIXER", c.mixer),
        _array("UNMIX", c.unmix),
        _array("INERTIA", c.inertia),
    ]
    return {
        "lift": int(c.lift),
        "horizontal": int(c.horizontal),
        "torque": int(c.torque),
        "motor_lag": int(c.motor_decay > 0),
        "correction_arrays": "\n".join(arrays),
        "lift_gain": _float(c.lift_gain),
        "lift_limit": _float(c.lift_limit),
        "torque_gain": _float(c.torque_gain),
        "torque_limit": _float(c.torque_limit),
        "motor_decay": _float(c.motor_decay),
        "motor_mean": _float(c.motor_mean),
        "stiffness": _float(c.stiffness),
        "mass": _float(c.mass),
        "vehicle_gravity": _float(c.gravity),
    }


def render_c(policy: LearnedPolicy, contract: ExportContract, version: str) -> dict[str, str]:
    """``{file name: text}`` of the header and source for ``policy``."""
    header, settings = policy.header, policy.header.observation
    dt = 1.0 / contract.control_hz
    facts = "\n".join(f" * {key}: {value}" for key, value in contract.metadata().items())
    weights = "\n".join(
        _array(f"W{i}", w) + "\n" + _array(f"B{i}", b) for i, (w, b) in enumerate(zip(policy.weights, policy.biases))
    )
    activation = {"tanh": "tanhf(x)", "relu": "(x) > 0.0f ? (x) : 0.0f"}[header.activation]
    observers = header.action.observers
    correction = None if observers is None else correction_constants(header.vehicle, observers, dt)
    header_text = _HEADER.format(
        version=version,
        facts=facts,
        control_hz=contract.control_hz,
        hover_rpm=_float(contract.hover_rpm),
        rpm_min=_float(contract.rpm_min),
        rpm_max=_float(contract.rpm_max),
        vehicle=contract.vehicle,
        thrust_quadratic=_float(contract.thrust_curve[0]),
        thrust_linear=_float(contract.thrust_curve[1]),
        thrust_constant=_float(contract.thrust_curve[2]),
        rising_from=_float(contract.rising_from),
        weight_bytes=4 * contract.weight_count,
        multiply_adds=contract.multiply_adds,
        observers=int(correction is not None),
        action_history=contract.action_history,
        rate_history=contract.rate_history,
    )
    source_text = _SOURCE.format(
        version=version,
        heading=int(settings.kind == "heading"),
        clip=int(settings.clip_position is not None),
        clip_position=_float(settings.clip_position or 0.0),
        position_scale=_float(settings.position_scale),
        integral=int(settings.integral_gain > 0),
        integral_gain=_float(settings.integral_gain),
        integral_limit=_float(settings.integral_limit),
        zone=int(settings.integral_zone is not None),
        integral_zone=_float(settings.integral_zone or 0.0),
        previous_action=int(settings.previous_action),
        previous_rates=int(settings.rate_history > 0),
        observed_rates=OBS_DIMS[settings.kind] - 3,
        disturbance=int(settings.disturbance_tau is not None),
        disturbance_gain=_float(low_pass_gain(dt, settings.disturbance_tau) if settings.disturbance_tau else 0.0),
        attitude_filter=int(settings.attitude_filter_tau is not None),
        attitude_gain=_float(low_pass_gain(dt, settings.attitude_filter_tau) if settings.attitude_filter_tau else 0.0),
        attitude_rates=int(settings.attitude_filter_rates),
        gravity=_float(contract.gravity or 0.0),
        bounded_mean=int(header.bounded_mean),
        action_scale=_float(header.action.scale),
        control_dt=_float(dt),
        max_rpm=_float(header.max_rpm),
        widest=max(settings.dim, *(w.shape[0] for w in policy.weights)),
        weights=weights,
        **_correction_defines(correction),
        activation=activation,
        layers=_layer_calls(w.shape for w in policy.weights),
    )
    return {HEADER_NAME: header_text, SOURCE_NAME: source_text, KBUILD_NAME: "obj-y += quadcurr_policy.o\n"}
