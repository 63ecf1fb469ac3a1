/* quadcurr_controller.c - a quadcurr policy as the Crazyflie's out-of-tree controller.
 *
 * The firmware calls controllerOutOfTree() at every stabilizer step (1 kHz). The policy runs at
 * QUADCURR_POLICY_CONTROL_HZ, in the control periods counted from the step counter (so 30 Hz
 * is exact on average, 33 or 34 ms apart), and the motor forces hold in between, as in
 * quadcurr's simulator. It flies to absolute position setpoints (the high-level commander's
 * takeoff/goTo, or cflib's send_position_setpoint); for any other setpoint the motors are
 * off and the policy's memory is forgotten, so every flight starts from a reset.
 */
#include <stdbool.h>
#include <stdint.h>

#include "app.h"
#include "FreeRTOS.h"
#include "task.h"
#include "controller.h"
#include "log.h"
#include "platform_defaults.h"

#include "quadcurr_convert.h"
#include "policy/quadcurr_policy.h"

#ifndef CONFIG_ENABLE_THRUST_BAT_COMPENSATED
#error "quadcurr's force map needs CONFIG_ENABLE_THRUST_BAT_COMPENSATED=y (see app-config)"
#endif

#define MAIN_LOOP_HZ 1000 /* RATE_MAIN_LOOP: the stabilizer step rate */
#define DEG_TO_RAD_F 0.0174532925199f

static quadcurr_policy_state_t memory;
static bool flying;
static uint32_t last_period;
static float target[4]; /* x, y, z (m), yaw (rad) */
static float policy_state[12];
static float rpm[4];
static float forces[4];

void appMain(void) {
  while (1) {
    vTaskDelay(M2T(2000)); /* the work happens in controllerOutOfTree() */
  }
}

void controllerOutOfTreeInit(void) {
  quadcurr_policy_reset(&memory);
  flying = false;
}

bool controllerOutOfTreeTest(void) { return true; }

static void motors_off(control_t *control) {
  flying = false;
  for (int i = 0; i < 4; ++i) {
    rpm[i] = 0.0f;
    forces[i] = 0.0f;
    control->normalizedForces[i] = 0.0f;
  }
}

void controllerOutOfTree(control_t *control, const setpoint_t *setpoint, const sensorData_t *sensors,
                         const state_t *state, const stabilizerStep_t stabilizerStep) {
  control->controlMode = controlModeForce;
  if (setpoint->mode.x != modeAbs || setpoint->mode.y != modeAbs || setpoint->mode.z != modeAbs) {
    motors_off(control);
    return;
  }
  const float quaternion[4] = {state->attitudeQuaternion.x, state->attitudeQuaternion.y, state->attitudeQuaternion.z,
                               state->attitudeQuaternion.w};
  const float position[3] = {state->position.x, state->position.y, state->position.z};
  const float velocity[3] = {state->velocity.x, state->velocity.y, state->velocity.z};
  const float gyro[3] = {sensors->gyro.x, sensors->gyro.y, sensors->gyro.z};
  quadcurr_state_from_estimate(quaternion, position, velocity, gyro, policy_state);
  const uint32_t period = (uint32_t)(((uint64_t)stabilizerStep * QUADCURR_POLICY_CONTROL_HZ) / MAIN_LOOP_HZ);
  if (!flying) {
    quadcurr_policy_reset(&memory);
    target[3] = policy_state[5]; /* without a yaw setpoint: hold the heading it starts with */
  }
  target[0] = setpoint->position.x;
  target[1] = setpoint->position.y;
  target[2] = setpoint->position.z;
  if (setpoint->mode.yaw == modeAbs) {
    target[3] = DEG_TO_RAD_F * setpoint->attitude.yaw;
  }
  if (!flying || period != last_period) {
    quadcurr_policy_step(&memory, policy_state, target, rpm);
    for (int i = 0; i < 4; ++i) {
      forces[i] = quadcurr_normalized_force(quadcurr_policy_thrust(rpm[i]), THRUST_MAX);
    }
    last_period = period;
    flying = true;
  }
  for (int i = 0; i < 4; ++i) {
    control->normalizedForces[i] = forces[i];
  }
}

LOG_GROUP_START(quadcurr)
LOG_ADD(LOG_FLOAT, rpm1, &rpm[0])
LOG_ADD(LOG_FLOAT, rpm2, &rpm[1])
LOG_ADD(LOG_FLOAT, rpm3, &rpm[2])
LOG_ADD(LOG_FLOAT, rpm4, &rpm[3])
LOG_ADD(LOG_FLOAT, targetX, &target[0])
LOG_ADD(LOG_FLOAT, targetY, &target[1])
LOG_ADD(LOG_FLOAT, targetZ, &target[2])
LOG_ADD(LOG_FLOAT, targetYaw, &target[3])
LOG_GROUP_STOP(quadcurr)
