# THE RETIRED LAYOUT, kept for the reference outputs (tests/data/reference/) and tests only: its
# crossed cables collide (the chords of pairs 1-3, 2-8, 4-6, 5-7 intersect at level poses).
# configs/field_robot_8_cable_crossed.yaml is the layout to use.
# An 8-cable suspended robot with a rigid platform (CoGiRo / IPAnema class, scaled to a field:
# 60 m x 40 m between four masts, pulleys 25 m up). Two pulleys per mast, one on each frame
# edge 1 m from the corner; the cables cross (CoGiRo's pattern: each cable runs to the
# platform's top corner on the far side along its edge), which gives the platform rotational
# stiffness about every axis while gravity keeps all cables taut.
# Rope: 8 mm steel 6x19 IWRC (docs/physics.md §8: 0.256 kg/m, 44.7 kN breaking load),
# EA ~ 100 GPa x 0.40 d^2 metallic area ~ 2.6e6 N.
name: field-robot-8-cable-rigid
gravity: 9.80665
platform:
  mass: 400.0                 # kg
  centre_of_mass: [0, 0, -0.2]   # body frame, m: below the reference point (the box centre)
  attachments:                # body frame, m: the 2 x 1.5 x 1 m box's top corners
    - [-1.0,  0.75, 0.5]      # from mast (+x, +y), x-edge pulley
    - [ 1.0, -0.75, 0.5]      # from mast (+x, +y), y-edge pulley
    - [ 1.0,  0.75, 0.5]      # from mast (-x, +y), x-edge pulley
    - [-1.0, -0.75, 0.5]      # from mast (-x, +y), y-edge pulley
    - [ 1.0, -0.75, 0.5]      # from mast (-x, -y), x-edge pulley
    - [-1.0,  0.75, 0.5]      # from mast (-x, -y), y-edge pulley
    - [-1.0, -0.75, 0.5]      # from mast (+x, -y), x-edge pulley
    - [ 1.0,  0.75, 0.5]      # from mast (+x, -y), y-edge pulley
cable:
  density: 0.256              # kg/m
  min_tension: 100.0          # N
  max_tension: 15000.0        # N, about a third of the breaking load
  stiffness: 2.6e6            # N, EA
exits:                        # m
  - [ 29.0,  20.0, 25.0]
  - [ 30.0,  19.0, 25.0]
  - [-29.0,  20.0, 25.0]
  - [-30.0,  19.0, 25.0]
  - [-29.0, -20.0, 25.0]
  - [-30.0, -19.0, 25.0]
  - [ 29.0, -20.0, 25.0]
  - [ 30.0, -19.0, 25.0]
