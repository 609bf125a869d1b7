# HMPE (Dyneema-class) 12-strand single braid, one vendor's table.
# Source: shared/reference/PHYSICS.md section 6 (minimum breaking loads; fibre-rope tables
# quote the working load at 5:1). About 10x steel's strength per weight.
name: hmpe-12-strand
cables:
  - {name: "HMPE 12-strand 9.5 mm",  diameter: 0.0095, density: 0.048, breaking_load: 80100.0}
  - {name: "HMPE 12-strand 12.7 mm", diameter: 0.0127, density: 0.088, breaking_load: 149700.0}
  - {name: "HMPE 12-strand 15.9 mm", diameter: 0.0159, density: 0.132, breaking_load: 212200.0}
