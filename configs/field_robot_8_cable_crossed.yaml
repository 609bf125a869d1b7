# An 8-cable suspended robot with a rigid platform in CoGiRo's crossed pattern (scaled to a
# field: 60 m x 40 m between four masts, pulleys 25 m up). Two pulleys per mast, one on each
# frame edge 1 m from the corner; each cable runs to the platform box's corner on the far side
# along its edge, so the two cables along an edge cross in plan (pairs 1-3, 2-8, 4-6, 5-7).
# Of the two cables arriving at a corner, one attaches at the box's top and one at its bottom,
# and of each crossing pair one is a top cable and the other a bottom one, so crossing cables
# pass at different heights (Gouttefarde, Collard, Riehl, Baradat, "Geometry selection of a
# redundantly actuated cable-suspended parallel robot", IEEE Trans. Robotics 31(2), 2015,
# doi:10.1109/TRO.2015.2400253). Level, over x in [-20, 20], y in [-12, 12], z in [3, 18] m,
# every pose of a 21 x 13 x 8 grid solves ok and the chords (straight segments attachment to
# exit) of cables not sharing an attachment stay at least 0.298 m apart (closest: pairs 1-3
# and 5-7 at the grid's corners near the floor; 99.6 % of the poses above 0.3 m).
# Rope: 8 mm steel 6x19 IWRC (docs/physics.md §8, configs/cables/steel_6x19_iwrc_1960.yaml:
# 0.256 kg/m, 44.7 kN breaking load),
# EA ~ 100 GPa x 0.40 d^2 metallic area ~ 2.6e6 N.
name: field-robot-8-cable-crossed
gravity: 9.80665
platform:
  mass: 400.0                 # kg
  centre_of_mass: [0, 0, -0.2]   # body frame, m: below the reference point (the box centre)
  inertia: [108.3, 166.7, 208.3, 0, 0, 0]  # kg m^2 about the centre of mass, body frame: a
                              # uniform 2 x 1.5 x 1 m box of 400 kg, m (b^2 + c^2) / 12 (an
                              # estimate; weigh and swing the real platform)
  attachments:                # body frame, m: the 2 x 1.5 x 1 m box's corners (z +-0.5)
    - [-1.0,  0.75,  0.5]     # from mast (+x, +y), x-edge pulley: top
    - [ 1.0, -0.75, -0.5]     # from mast (+x, +y), y-edge pulley: bottom
    - [ 1.0,  0.75, -0.5]     # from mast (-x, +y), x-edge pulley: bottom (crosses 1)
    - [-1.0, -0.75,  0.5]     # from mast (-x, +y), y-edge pulley: top
    - [ 1.0, -0.75,  0.5]     # from mast (-x, -y), x-edge pulley: top
    - [-1.0,  0.75, -0.5]     # from mast (-x, -y), y-edge pulley: bottom (crosses 4)
    - [-1.0, -0.75, -0.5]     # from mast (+x, -y), x-edge pulley: bottom (crosses 5)
    - [ 1.0,  0.75,  0.5]     # from mast (+x, -y), y-edge pulley: top (crosses 2)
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
environment:
  floor: 0.0                  # m, the ground
  clearance: 0.5              # m, from a cable to the floor
  cable_gap: 0.1              # m, smallest allowed distance between two cables' curves
