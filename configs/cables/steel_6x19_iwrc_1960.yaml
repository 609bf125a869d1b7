# Steel wire rope, stranded, 6x19 (or 6x36) class with an independent wire rope core (IWRC),
# rope grade R_r = 1960 N/mm^2 (docs/physics.md §8).
# Source: the formulas of ISO 2408, "Steel wire ropes - Requirements" (d the nominal diameter
# in mm):
#   minimum breaking force  F_min = K d^2 R_r / 1000 kN, with the minimum breaking force factor
#                           K = 0.356 of 6x19 and 6x36 class ropes with IWRC;
#   mass per length         about 0.40 d^2 kg per 100 m (nominal length mass factor 0.40).
#   Example, 10 mm: 0.356 x 10^2 x 1960 / 1000 = 69.78 kN and 0.40 x 10^2 / 100 = 0.400 kg/m;
#   each row below is these two formulas, the breaking force rounded down to 0.1 kN (a
#   minimum is never rounded up: 69.7 kN).
#   axial stiffness         EA = E A_m, with A_m about 0.40 d^2 mm^2 of metallic area and a
#                           rope modulus E of the order of 100 kN/mm^2 for stranded 6-strand
#                           ropes with IWRC (it rises as the rope beds in; wire-rope handbooks
#                           such as K. Feyrer's "Wire Ropes" (Springer) give it per
#                           construction; not checked here against a copy), so EA about
#                           40 d^2 kN: an estimate to +-20 %, for elastic robots, whose
#                           cable selection re-solves each rope with its own EA.
# K and the mass factor are the usual values for this rope class; they were not checked here
# against a copy of the standard's tables, and a maker's ropes differ by construction
# (treat each figure as +-3 %). Confirm against ISO 2408's table for the construction and the
# supplier's datasheet before buying.
name: steel-6x19-iwrc-1960
# This catalogue's own sizing defaults (a study's explicit sizing.drum_ratio or
# sizing.safety_factor overrides them; docs/physics.md §8):
#   safety_factor 5: the usual general-purpose coefficient of utilisation Z_p of running steel
#     wire ropes; it lies between the Z_p of mechanism classes M5 (4.5) and M6 (5.6) of
#     ISO 4308-1 / FEM 1.001 (ISO 16625 has since replaced ISO 4308-1).
#   drum_ratio 20: the minimum drum D/d (coefficient h1 of drums) of class M6 in the same
#     tables, the class whose Z_p (5.6) covers 5; class M5's is 18. Values as recorded in
#     docs/physics.md §8, not re-checked here against a copy of the standard; choose the class
#     for the robot's duty (EN 13001-3-2 gives the equivalent verification for cranes).
safety_factor: 5.0
drum_ratio: 20.0
cables:
  - {name: "steel 6x19 IWRC 4 mm",  diameter: 0.004, density: 0.064, breaking_load: 11100.0, stiffness: 6.4e+05}
  - {name: "steel 6x19 IWRC 5 mm",  diameter: 0.005, density: 0.100, breaking_load: 17400.0, stiffness: 1e+06}
  - {name: "steel 6x19 IWRC 6 mm",  diameter: 0.006, density: 0.144, breaking_load: 25100.0, stiffness: 1.44e+06}
  - {name: "steel 6x19 IWRC 8 mm",  diameter: 0.008, density: 0.256, breaking_load: 44600.0, stiffness: 2.56e+06}
  - {name: "steel 6x19 IWRC 10 mm", diameter: 0.010, density: 0.400, breaking_load: 69700.0, stiffness: 4e+06}
  - {name: "steel 6x19 IWRC 12 mm", diameter: 0.012, density: 0.576, breaking_load: 100400.0, stiffness: 5.76e+06}
