/* Host-side batch entry points over the exported controller, for quadcurr's own checks
 * (parity tests, `quadcurr evaluate controller=exported`); not part of what a vehicle runs. */
#include "quadcurr_policy.h"

int quadcurr_batch_memory_floats(void) { return (int)(sizeof(quadcurr_policy_state_t) / sizeof(float)); }

void quadcurr_batch_reset(quadcurr_policy_state_t *memory, int n) {
  for (int k = 0; k < n; ++k) quadcurr_policy_reset(&memory[k]);
}

void quadcurr_batch_step(quadcurr_policy_state_t *memory, int n, const float *states, const float *targets, float *rpm_out) {
  for (int k = 0; k < n; ++k) quadcurr_policy_step(&memory[k], &states[12 * k], &targets[4 * k], &rpm_out[4 * k]);
}
