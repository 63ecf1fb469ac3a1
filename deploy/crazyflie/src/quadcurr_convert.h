/* quadcurr_convert.h - the Crazyflie firmware's state estimate in the policy's conventions,
 * and the policy's RPMs as the firmware's normalized motor forces. No firmware includes, so
 * quadcurr's tests compile and check these on the host. Each conversion: see ../README.md. */
#ifndef QUADCURR_CONVERT_H
#define QUADCURR_CONVERT_H

/* quaternion_xyzw: state->attitudeQuaternion (body to world, not the legacy pitch-inverted
 * attitude); position, velocity: state->position (m), state->velocity (m/s), world frame;
 * gyro_deg_s: sensors->gyro, body rates in deg/s. state_out: the policy's 12-vector. */
void quadcurr_state_from_estimate(const float quaternion_xyzw[4], const float position[3], const float velocity[3],
                                  const float gyro_deg_s[3], float state_out[12]);

/* control->normalizedForces[i] for a motor's thrust in N (quadcurr_policy_thrust of its RPM, the
 * curve the policy was trained on): thrust / thrust_max, within [0, 1]. */
float quadcurr_normalized_force(float thrust, float thrust_max);

#endif /* QUADCURR_CONVERT_H */
