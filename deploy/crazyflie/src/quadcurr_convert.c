/* quadcurr_convert.c - see quadcurr_convert.h. */
#include "quadcurr_convert.h"

#include <math.h>

#define DEG_TO_RAD_F 0.0174532925199f

void quadcurr_state_from_estimate(const float quaternion_xyzw[4], const float position[3], const float velocity[3],
                                  const float gyro_deg_s[3], float state_out[12]) {
  const float x = quaternion_xyzw[0], y = quaternion_xyzw[1], z = quaternion_xyzw[2], w = quaternion_xyzw[3];
  /* body-to-world rotation matrix of the unit quaternion */
  const float r[3][3] = {
      {1.0f - 2.0f * (y * y + z * z), 2.0f * (x * y - w * z), 2.0f * (x * z + w * y)},
      {2.0f * (x * y + w * z), 1.0f - 2.0f * (x * x + z * z), 2.0f * (y * z - w * x)},
      {2.0f * (x * z - w * y), 2.0f * (y * z + w * x), 1.0f - 2.0f * (x * x + y * y)},
  };
  float sin_pitch = 2.0f * (w * y - z * x);
  sin_pitch = sin_pitch > 1.0f ? 1.0f : (sin_pitch < -1.0f ? -1.0f : sin_pitch);
  for (int i = 0; i < 3; ++i) {
    state_out[i] = position[i];
    state_out[6 + i] = velocity[i];
  }
  /* Euler angles as R = Rz(yaw) Ry(pitch) Rx(roll): roll and yaw as the firmware's
   * state->attitude, pitch with the sign the legacy attitude flips back */
  state_out[3] = atan2f(2.0f * (w * x + y * z), 1.0f - 2.0f * (x * x + y * y));
  state_out[4] = asinf(sin_pitch);
  state_out[5] = atan2f(2.0f * (w * z + x * y), 1.0f - 2.0f * (y * y + z * z));
  /* the gyro measures body rates in deg/s; the policy sees the angular velocity in the world frame in rad/s */
  for (int i = 0; i < 3; ++i) {
    state_out[9 + i] = DEG_TO_RAD_F * (r[i][0] * gyro_deg_s[0] + r[i][1] * gyro_deg_s[1] + r[i][2] * gyro_deg_s[2]);
  }
}

float quadcurr_normalized_force(float thrust, float thrust_max) {
  const float force = thrust / thrust_max;
  return force < 0.0f ? 0.0f : (force > 1.0f ? 1.0f : force);
}
