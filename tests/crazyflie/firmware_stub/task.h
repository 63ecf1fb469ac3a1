#ifndef TASK_H
#define TASK_H
static inline void vTaskDelay(unsigned int ticks) { (void)ticks; }
#endif
