# Steel wire rope 6x19 (or 6x36) IWRC, rope grade 1960 N/mm^2.
# Source: shared/reference/PHYSICS.md section 6: ISO 2408 minimum breaking force
# F_min = K d^2 R_r / 1000 kN with K ~ 0.356, mass ~ 0.40 d^2 kg/100 m (d in mm).
# Treat as +-3 %; confirm with a supplier's datasheet before buying.
name: steel-6x19-iwrc-1960
cables:
  - {name: "steel 6x19 IWRC 4 mm",  diameter: 0.004, density: 0.064, breaking_load: 11200.0}
  - {name: "steel 6x19 IWRC 5 mm",  diameter: 0.005, density: 0.100, breaking_load: 17400.0}
  - {name: "steel 6x19 IWRC 6 mm",  diameter: 0.006, density: 0.144, breaking_load: 25100.0}
  - {name: "steel 6x19 IWRC 8 mm",  diameter: 0.008, density: 0.256, breaking_load: 44700.0}
  - {name: "steel 6x19 IWRC 10 mm", diameter: 0.010, density: 0.400, breaking_load: 69800.0}
  - {name: "steel 6x19 IWRC 12 mm", diameter: 0.012, density: 0.576, breaking_load: 100500.0}
