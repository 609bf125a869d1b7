# The 8-cable rigid-platform field robot in CoGiRo's crossed pattern
# (configs/field_robot_8_cable_crossed.yaml: half the cables at the box's bottom corners, so
# crossing cables pass at different heights): elastic sagging cables against the massless
# straight model, over the workspace where that layout is feasible at level orientation, and
# along a path that turns the platform; grid over platform mass and rope stiffness. The sizing
# pass keeps the study's min-variance distribution, the one the cables are checked with: a
# min-max distribution fixes only the largest tension and leaves the other cables free to go
# slack, and on this layout their sag brought crossing cables within the 0.1 m cable_gap at
# 46-65 of the 479 required poses and samples of every catenary design (65 at 200 kg, 46 at
# 400 kg, measured 2026-12-23; 73-86 with the min-max solver of 2026-12-15).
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
  - name: diagonal-turning         # corner to corner, turning from yaw 0 to 0.3 rad
    waypoints:                     # [t s, x, y, z m, roll, pitch, yaw rad]
      - [0, -20, -12, 4, 0, 0, 0]
      - [20, 20, 12, 16, 0, 0, 0.3]
    samples: 101
    profile: smooth                # solved with the platform's inertia (dynamics: true)
sizing:
  objective: min-variance          # the distribution the cables are checked with (above)
  safety_factor: 3.15              # Z_p of class M1 (docs/physics.md §8); raise for your duty
  catalogue: ../configs/cables/steel_6x19_iwrc_1960.yaml
  drum_radius: 0.15                # m
  drum_ratio: 18
  gear_ratio: 20
  efficiency: 0.9
  motor_inertia: 5.0e-4            # kg m^2
  drum_inertia: 1.0e-2             # kg m^2
