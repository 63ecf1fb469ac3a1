/* With the firmware's own headers and power_distribution_quadrotor.c (an opt-in test, given a
 * firmware checkout): the app's control output through the firmware's power distribution,
 * as the per-motor thrust commands the motor layer receives. */
#include "console.h"
#include "controller.h"
#include "eprintf.h"
#include "power_distribution.h"

int consolePutchar(int ch) { return ch; }

int eprintf(putc_t putcf, const char *fmt, ...) {
  (void)putcf;
  (void)fmt;
  return 0;
}

void firmware_step(const float quaternion_xyzw[4], const float position[3], const float velocity[3],
                   const float gyro_deg_s[3], const float setpoint_xyz_yaw_deg[4], uint32_t step, int32_t thrust_out[4]) {
  state_t state = {0};
  sensorData_t sensors = {0};
  setpoint_t setpoint = {0};
  control_t control = {0};
  state.attitudeQuaternion.x = quaternion_xyzw[0];
  state.attitudeQuaternion.y = quaternion_xyzw[1];
  state.attitudeQuaternion.z = quaternion_xyzw[2];
  state.attitudeQuaternion.w = quaternion_xyzw[3];
  state.position.x = position[0];
  state.position.y = position[1];
  state.position.z = position[2];
  state.velocity.x = velocity[0];
  state.velocity.y = velocity[1];
  state.velocity.z = velocity[2];
  sensors.gyro.x = gyro_deg_s[0];
  sensors.gyro.y = gyro_deg_s[1];
  sensors.gyro.z = gyro_deg_s[2];
  setpoint.position.x = setpoint_xyz_yaw_deg[0];
  setpoint.position.y = setpoint_xyz_yaw_deg[1];
  setpoint.position.z = setpoint_xyz_yaw_deg[2];
  setpoint.attitude.yaw = setpoint_xyz_yaw_deg[3];
  setpoint.mode.x = setpoint.mode.y = setpoint.mode.z = setpoint.mode.yaw = modeAbs;
  controllerOutOfTreeInit();
  controllerOutOfTree(&control, &setpoint, &sensors, &state, step);
  motors_thrust_uncapped_t thrust;
  powerDistribution(&control, &thrust);
  for (int i = 0; i < 4; ++i) thrust_out[i] = thrust.list[i];
}
