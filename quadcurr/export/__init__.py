"""The learned controller outside Python: ONNX for runtimes, dependency-free C for the
Crazyflie firmware, and the compiled C back in Python to prove it is the same controller.

What is exported is the whole controller ``load_policy`` returns — observation transform,
memory (integral, previous action), actor, squashing and the action → RPM map — so a user
re-implements nothing. ``contract.py`` holds what every format states about it.
"""
