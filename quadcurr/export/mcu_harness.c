/* The exported controller and the Crazyflie app's conversions on the emulated MCU, fed by the
 * host through semihosting: records in mcu_in.bin (an int32 operation, then its float32
 * inputs), answers in mcu_out.bin. Every policy step is timed with SysTick on the core clock
 * (under `-icount` the emulator's clock advances per instruction) and its stack depth measured
 * by painting the stack below the caller's frame. Not part of what a vehicle runs. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "quadcurr_policy.h"
#ifdef QUADCURR_CONVERT /* the Crazyflie app's conversions, when built with them */
#include "quadcurr_convert.h"
#endif

enum { OP_END = 0, OP_RESET = 1, OP_STEP = 2, OP_CONVERT = 3, OP_FORCE = 4 };

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define PAINT 0xC0FFEE11u
#define PAINT_WORDS 2048u
#define CALIBRATION_LOOPS 50000u /* 8 KB below the caller's frame: far more than a step needs */

extern uint32_t _stack_limit;
static quadcurr_policy_state_t memory;

static void read_exactly(FILE *in, void *buffer, size_t bytes) {
  if (fread(buffer, 1, bytes, in) != bytes) exit(4);
}

static uint32_t ticks_now(void) { return SYST_CVR; }

static uint32_t ticks_since(uint32_t start) { return (start - SYST_CVR) & 0x00FFFFFFu; } /* SysTick counts down */

/* One timed, stack-measured step; the paint below this frame is checked afterwards. */
static __attribute__((noinline)) void measured_step(const float input[16], float rpm[4], uint32_t *ticks, uint32_t *stack) {
  uint32_t *sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  uint32_t *low = sp - PAINT_WORDS > &_stack_limit ? sp - PAINT_WORDS : &_stack_limit;
  for (uint32_t *w = low; w < sp - 16; ++w) *w = PAINT;
  uint32_t start = ticks_now();
  quadcurr_policy_step(&memory, input, input + 12, rpm);
  *ticks = ticks_since(start);
  uint32_t *w = low;
  while (w < sp - 16 && *w == PAINT) ++w;
  *stack = (uint32_t)((uint8_t *)sp - (uint8_t *)w);
}

int main(void) {
  SYST_RVR = 0x00FFFFFFu;
  SYST_CVR = 0;
  SYST_CSR = 5u; /* enabled, on the processor clock, no interrupt */
  FILE *in = fopen("mcu_in.bin", "rb");
  FILE *out = fopen("mcu_out.bin", "wb");
  if (!in || !out) return 2;
  uint32_t start = ticks_now();
  uint32_t overhead = ticks_since(start); /* what timing nothing reads */
  start = ticks_now();
  uint32_t loops = CALIBRATION_LOOPS; /* two instructions an iteration: ticks per instruction */
  __asm volatile("1: subs %0, %0, #1\n\tbne 1b" : "+r"(loops) : : "cc");
  uint32_t calibration[3] = {overhead, ticks_since(start), (uint32_t)sizeof(quadcurr_policy_state_t)};
  fwrite(calibration, sizeof calibration, 1, out);
  quadcurr_policy_reset(&memory);
  for (;;) {
    int32_t op;
    read_exactly(in, &op, sizeof op);
    if (op == OP_END) break;
    if (op == OP_RESET) {
      quadcurr_policy_reset(&memory);
    } else if (op == OP_STEP) {
      float input[16], answer[8];
      uint32_t cost[2];
      read_exactly(in, input, sizeof input);
      measured_step(input, answer, &cost[0], &cost[1]);
      for (int i = 0; i < 4; ++i) answer[4 + i] = quadcurr_policy_thrust(answer[i]);
      fwrite(answer, sizeof answer, 1, out);
      fwrite(cost, sizeof cost, 1, out);
#ifdef QUADCURR_CONVERT
    } else if (op == OP_CONVERT) {
      float input[13], state[12];
      read_exactly(in, input, sizeof input);
      quadcurr_state_from_estimate(input, input + 4, input + 7, input + 10, state);
      fwrite(state, sizeof state, 1, out);
    } else if (op == OP_FORCE) {
      float input[2];
      read_exactly(in, input, sizeof input);
      float force = quadcurr_normalized_force(input[0], input[1]);
      fwrite(&force, sizeof force, 1, out);
#endif
    } else {
      return 5;
    }
  }
  fclose(out);
  fclose(in);
  return 0;
}
