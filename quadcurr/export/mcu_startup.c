/* Start-up for the exported controller on an emulated STM32F405 (QEMU's netduinoplus2, a
 * Cortex-M4F): the vector table, the FPU switched on (as the firmware's SystemInit does), .data
 * copied from flash and .bss cleared, semihosting opened, then main(). Clocks and peripherals
 * are left alone: the checks need the core, its FPU and newlib, nothing else. */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern int main(void);
extern void initialise_monitor_handles(void);

void reset_handler(void);
void _init(void);
void _fini(void);

/* newlib's exit() runs the C++ destructors' hooks; without crt files they are ours, empty */
void _init(void) {}
void _fini(void) {}

static void fault_handler(void) {
  exit(3); /* a hard fault ends the emulator with a status the host reads */
}

__attribute__((section(".isr_vector"), used)) static const void *const vector_table[16] = {
    &_estack, (void *)reset_handler, (void *)fault_handler, (void *)fault_handler, (void *)fault_handler,
    (void *)fault_handler, (void *)fault_handler, 0, 0, 0, 0, (void *)fault_handler, (void *)fault_handler, 0,
    (void *)fault_handler, (void *)fault_handler,
};

void reset_handler(void) {
  volatile uint32_t *const cpacr = (uint32_t *)0xE000ED88u;
  *cpacr |= 0xFu << 20; /* CP10 and CP11: full access to the FPU */
  __asm volatile("dsb\n\tisb");
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t *dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  initialise_monitor_handles();
  exit(main());
}
