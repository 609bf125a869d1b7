# The 8-cable rigid-platform field robot in CoGiRo's crossed pattern
# (configs/field_robot_8_cable_crossed.yaml: half the cables at the box's bottom corners, so
# crossing cables pass at different heights): elastic sagging cables against the massless
# straight model, over the workspace where that layout is feasible at level orientation, and
# along a path that turns the platform; grid over platform mass and rope stiffness; the sizing
# pass uses min-max, the smallest worst-case tension any tension distribution allows.
name: field-robot-8-cable-crossed
robot: ../configs/field_robot_8_cable_crossed.yaml
models: [catenary, straight]
objective: min-variance
grid:
  platform.mass: [200, 400]        # kg
  cable.stiffness: [1.3e6, 2.6e6]  # N, EA (a 2.6e6 N rope, and one half as stiff)
workspace:                         # m; the platform level (roll = pitch = yaw = 0)
  x: {min: -20, max: 20, num: 9}
  y: {min: -12, max: 12, num: 7}
  z: {min: 3, max: 18, num: 6}
  orientation: [0, 0, 0]           # rad
trajectories:
  - name: diagonal-turning         # corner to corner, yawed 0.3 rad
    from: [-20, -12, 4]
    to: [20, 12, 16]
    duration: 20.0
    orientation: [0, 0, 0.3]
    samples: 101
    profile: smooth
sizing:
  objective: min-max               # size for the best distribution, not the workspace's
  safety_factor: 3.15              # Z_p of class M1 (docs/physics.md §8); raise for your duty
  catalogue: ../configs/cables/steel_6x19_iwrc_1960.yaml
  drum_radius: 0.15                # m
  drum_ratio: 18
  gear_ratio: 20
  efficiency: 0.9
  motor_inertia: 5.0e-4            # kg m^2
  drum_inertia: 1.0e-2             # kg m^2
