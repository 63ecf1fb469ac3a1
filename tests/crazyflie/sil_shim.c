/* Drives the app's controllerOutOfTree() from the tests with the firmware's structs filled
 * from plain arrays: what the estimator and the commander would hand it. */
#include "controller.h"

void sil_init(void) { controllerOutOfTreeInit(); }

void sil_step(const float quaternion_xyzw[4], const float position[3], const float velocity[3], const float gyro_deg_s[3],
              const float setpoint_xyz_yaw_deg[4], int position_mode, uint32_t step, float forces_out[4]) {
  state_t state = {0};
  sensorData_t sensors = {0};
  setpoint_t setpoint = {0};
  control_t control = {{0}, controlModeLegacy};
  state.attitudeQuaternion = (quaternion_t){quaternion_xyzw[0], quaternion_xyzw[1], quaternion_xyzw[2], quaternion_xyzw[3]};
  state.position = (point_t){0, position[0], position[1], position[2]};
  state.velocity = (velocity_t){0, velocity[0], velocity[1], velocity[2]};
  sensors.gyro.x = gyro_deg_s[0];
  sensors.gyro.y = gyro_deg_s[1];
  sensors.gyro.z = gyro_deg_s[2];
  setpoint.position = (point_t){0, setpoint_xyz_yaw_deg[0], setpoint_xyz_yaw_deg[1], setpoint_xyz_yaw_deg[2]};
  setpoint.attitude.yaw = setpoint_xyz_yaw_deg[3];
  const stab_mode_t mode = position_mode ? modeAbs : modeDisable;
  setpoint.mode = (setpoint_mode_t){mode, mode, mode, modeDisable, modeDisable, mode, modeDisable};
  controllerOutOfTree(&control, &setpoint, &sensors, &state, step);
  for (int i = 0; i < 4; ++i) forces_out[i] = control.controlMode == controlModeForce ? control.normalizedForces[i] : -1.0f;
}
