# The camera robot of Liu & Qiu (2015), section 4.1 and Table 1 of
# "Cable tension distributions of a cable-driven parallel robot with non-negligible cable mass".
# Values as checked in docs/physics.md §7.
name: liu-qiu-2015-camera-robot
gravity: 9.8            # m/s^2 (the paper's value)
platform:
  mass: 50.0            # kg, "the end effector mass has been chosen to be 50 kg"
cable:
  density: 0.188        # kg/m
  min_tension: 10.0     # N, T_s,min
  max_tension: 10000.0  # N, T_s,max
exits:                  # m, Table 1: where each cable leaves its pulley
  - [0, 0, 23]
  - [100, 0, 23]
  - [100, 90, 23]
  - [0, 90, 23]
environment:            # not in the paper: its heights are heights above the ground (z = 0)
  floor: 0.0            # m, the ground under the robot
  clearance: 0.5        # m, a margin chosen here: no cable within 0.5 m of the ground
