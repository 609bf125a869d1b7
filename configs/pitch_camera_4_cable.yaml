# A 4-cable point-mass camera robot over a football pitch: one mast at each corner of a
# 125 m x 90 m field (the largest pitch the Laws of the Game allow is 120 m x 90 m, plus a
# margin for the touchlines), each cable leaving its pulley 35 m up, and a 40 kg camera head.
# An illustrative design, not a built system: the rope is the lightest size of
# configs/cables/hmpe_12_strand.yaml, whose figures that file says must be confirmed against
# the maker's datasheet; the tension bounds are chosen, not sourced.
name: pitch-camera-4-cable
gravity: 9.81           # m/s^2
platform:
  mass: 40.0            # kg, camera head with gimbal
cable:
  density: 0.048        # kg/m, HMPE 12-strand 9.5 mm (configs/cables/hmpe_12_strand.yaml)
  min_tension: 50.0     # N, keeps every rope taut on its drum
  max_tension: 30000.0  # N, 30 kN winch limit (under the rope's 80.1 kN breaking load)
exits:                  # m: where each cable leaves its pulley, at the top of a corner mast
  - [0, 0, 35]
  - [125, 0, 35]
  - [125, 90, 35]
  - [0, 90, 35]
environment:            # what the cables must keep clear of
  floor: 0.0            # m, the pitch's surface (z)
  clearance: 2.0        # m, above players' heads and the ball's usual height
