# A 70 s inspection mission (paper §VI, Fig. 8 in spirit): three columns, each viewed at two
# altitudes from a side that needs a large yaw, then four poses along a circular wall (radius
# 4 m around (0, -1)) flown 1 m from it, always facing it, so the yaw sweeps through ±180°.
name: inspection
trials: 1
start: {position: [0.0, 0.0, 1.0], yaw_deg: 0.0}
waypoints:
  - {label: column1_low,  position: [1.0, 1.0, 0.8],  yaw_deg: 90.0,   hold_s: 7.0}
  - {label: column1_high, position: [1.0, 1.0, 1.6],  yaw_deg: 90.0,   hold_s: 7.0}
  - {label: column2_low,  position: [-0.5, 1.5, 1.2], yaw_deg: 150.0,  hold_s: 7.0}
  - {label: column2_high, position: [-0.5, 1.5, 2.0], yaw_deg: -160.0, hold_s: 7.0}
  - {label: column3_low,  position: [-1.5, 0.0, 1.0], yaw_deg: -100.0, hold_s: 7.0}
  - {label: column3_high, position: [-1.5, 0.0, 1.5], yaw_deg: -60.0,  hold_s: 7.0}
wall:
  center: [0.0, -1.0]
  radius: 4.0
  standoff: 1.0
  altitude: 1.2
  from_deg: 150.0
  to_deg: 270.0
  poses: 4
  hold_s: 7.0
