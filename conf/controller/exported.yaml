# The C controller `quadcurr export format=c` wrote to `policy=DIR`, compiled with the system
# compiler and flown through ctypes: what runs on the vehicle, checked in simulation.
name: exported
