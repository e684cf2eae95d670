# A global-shutter stereo pair as flown on many research MAVs (e.g. two
# 752x480 MT9V034 sensors, ~100 deg lens, rectified to a pinhole with
# residual radial distortion), 0.2 m voxels for a coarser, faster map,
# a box body, and a 3D lattice: climbs and descents within the vertical FOV.
name: stereo-752x480
camera:
  width: 752
  height: 480
  fx: 420.0
  fy: 420.0
  cx: 372.1
  cy: 243.6
  distortion: [-0.02, 0.004, 0.0, 0.0, 0.0]
  depth_range: [0.5, 6.0]
  coverage_range: 4.0
camera_to_body:
  translation: [0.12, 0.0, -0.03]
  rotation_rpy_deg: [0, 0, 0]
voxel_size: 0.2
lattice_spacing: 0.4
yaws:
  count: 16
body:
  shape: box
  size: [0.5, 0.5, 0.2]
motion:
  speed: 1.5
  yaw_rate_deg: 60
  vertical_moves: true
  max_step: 2
coverage:
  theta_max_deg: 60
  min_pixels: 12
planner:                      # excov-sim's planner (not table geometry: not in the table or its signature)
  lambda: 0.25                # U1's lambda, per second of flight
  kappa: 1.5                  # coverage budget B = kappa * l_min(a, b)
  samples: 40                 # N sampled states for the coverage path
  solver: heuristic           # heuristic | cbc
  time_limit_s: 3             # the solver's time budget, s
  replan_fraction: 0.5        # replan when I(goal) drops below this fraction of its value at selection
  min_gain: 0                 # stop when no candidate goal has I(s) > min_gain
  seed: 1                     # sampling seed
  finish_samples: 200         # after exploration, coverage goals from this many sampled states a replan (0: stop, as the paper)
  finish_min_faces: 50        # ... until no sampled state sees this many unobserved good faces
  far_goals: true             # coverage: after exploration, fly to states that see unknown space from afar (false: the paper)
  far_min_gain: 50            # ... that see more than this many unknown voxels
