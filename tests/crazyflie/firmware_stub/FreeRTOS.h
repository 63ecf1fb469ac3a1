#ifndef FREERTOS_H
#define FREERTOS_H
#define M2T(X) ((unsigned int)(X))
#endif
