# A learned policy: the file named by `policy=` (or the shipped one), flown deterministically.
name: ppo
