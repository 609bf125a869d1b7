# The camera robot of Liu & Qiu (2015): both cable models along the paper's sloping path
# (section 4.1: (25, 25, 5) -> (65, 53, 18) m in 10 s), over a workspace grid, for a small
# grid of platform masses and pulley heights. See shared PHYSICS.md section 4 for what the
# paper's example really gives.
name: liu-qiu-2015-camera-robot
robot: ../configs/liu_qiu_2015_camera_robot.yaml
models: [catenary, straight]
objective: min-variance            # the paper's Eq. (8)
grid:
  platform.mass: [25, 50, 100]     # kg; 50 is the paper's
  exits.height: [23, 30]           # m; 23 is the paper's
workspace:
  x: {min: 5, max: 95, num: 46}
  y: {min: 5, max: 85, num: 41}
  z: {min: 0, max: 20, num: 21}
trajectories:
  - name: sloping-line             # the paper's path, at constant speed
    from: [25, 25, 5]
    to: [65, 53, 18]
    duration: 10.0
    samples: 101
  - name: survey                   # a smooth waypoint path, at rest at each waypoint
    waypoints: [[0, 20, 20, 4], [6, 80, 20, 4], [12, 80, 70, 10]]
    profile: smooth
    samples: 121
