# The 4-cable camera robot over a football pitch (configs/pitch_camera_4_cable.yaml): both
# cable models over the playing area, from 2 m to 20 m above the grass, for a small grid of
# mast heights and camera-head masses, and along two 40 m camera moves solved with the head's
# inertia; sizes the HMPE rope and the winch motors. Every cable
# keeps 2 m from the pitch (the robot's environment, docs/physics.md §9): near the edges, a
# platform 2 m up cannot hold its far cable that high, so no sagging-cable design meets this
# whole workspace.
name: pitch-camera
robot: ../configs/pitch_camera_4_cable.yaml
models: [catenary, straight]
objective: min-variance
grid:
  exits.height: [25, 30, 35, 40]   # m; 35 is the robot file's
  platform.mass: [25, 40]          # kg; 40 is the robot file's
workspace:                         # the required workspace, m: the pitch less 10-11 m margins
  x: {min: 10, max: 115, num: 10}
  y: {min: 11, max: 79, num: 8}
  z: {min: 2, max: 20, num: 5}
trajectories:                      # camera moves, solved with the head's inertia (docs/physics.md §10)
  - name: across-centre            # 40 m in 6 s: peaks 12.5 m/s and 6.42 m/s^2
    waypoints: [[0, 42.5, 45, 10], [6, 82.5, 45, 10]]   # [t s, x, y, z m]
    profile: smooth
    samples: 121
  - name: along-touchline
    waypoints: [[0, 42.5, 13, 18], [6, 82.5, 13, 18]]
    profile: smooth
    samples: 121
sizing:
  safety_factor: 5                 # Z_p, docs/physics.md §8: fibre tables quote 5:1
  catalogue: ../configs/cables/hmpe_12_strand.yaml
  select_cable: true               # choose the rope, with density feedback
  drum_radius: 0.15                # m, to the rope axis (D/d >= 18 for every catalogue rope)
  drum_ratio: 18                   # minimum D/d
  gear_ratio: 7                    # the moves reel up to 12.5 m/s: about 5,400 rpm at the motor
  efficiency: 0.9
  motor_inertia: 2.0e-4            # kg m^2
  drum_inertia: 2.0e-3             # kg m^2
