#ifndef LOG_H
#define LOG_H
#define LOG_FLOAT 7
#define LOG_GROUP_START(NAME)
#define LOG_ADD(TYPE, NAME, ADDRESS)
#define LOG_GROUP_STOP(NAME)
#endif
