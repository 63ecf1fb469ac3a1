# Pushes while hovering at T: at push_at_s each drone's velocity jumps by J/m (m = 27 g) in a
# random direction (or `direction`); recovery is scored from the push on
# (docs/specification.md §3).
name: disturbance
trials: 30            # split evenly over the impulse sizes
target: {position: [0.0, 0.0, 1.0], yaw_deg: 0.0}
impulses_Ns: [0.005, 0.01, 0.02]   # Δv = 0.19, 0.37, 0.74 m/s
direction: null       # null: uniform on the sphere; or e.g. [1.0, 0.0, 0.0]
push_at_s: 1.0
seconds: 8.0
