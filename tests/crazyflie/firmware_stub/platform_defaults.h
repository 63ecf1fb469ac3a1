#ifndef PLATFORM_DEFAULTS_H
#define PLATFORM_DEFAULTS_H
#define THRUST_MAX 0.12f /* N per motor: platform_defaults_cf2.h, battery compensation on */
#endif
