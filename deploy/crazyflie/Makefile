# The quadcurr policy as an out-of-tree controller app of the Crazyflie firmware.
#   quadcurr export format=c out=deploy/crazyflie/src/policy   (once per policy)
#   make CRAZYFLIE_BASE=<crazyflie-firmware checkout>           (build)
#   make CRAZYFLIE_BASE=<...> cload                             (flash over the radio)
# The firmware's Kbuild system does the work; see README.md.
CRAZYFLIE_BASE ?= $(error set CRAZYFLIE_BASE to a crazyflie-firmware checkout)
OOT_CONFIG := $(PWD)/app-config

include $(CRAZYFLIE_BASE)/tools/make/oot.mk
