#ifndef PLATFORM_DEFAULTS_H
#define PLATFORM_DEFAULTS_H
#define CONFIG_ENABLE_THRUST_BAT_COMPENSATED 1
#define THRUST_MAX 0.12f /* N per motor: platform_defaults_cf2.h, battery compensation on */
#endif
