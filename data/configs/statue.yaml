# For tall outdoor structures (the christmore.pcd statue in
# ../shared/data/environments/, 37 m tall): the reference camera with a
# longer depth range (0.5-8 m, a stereo or outdoor ToF sensor), 0.4 m
# voxels, and vertical moves, so the MAV climbs around the structure
# instead of flying at one height. 0.4 m, not 0.2 m: at 0.2 m the 14 x 41 x
# 40 m flight volume holds about 6 million lattice states and one coverage
# run did not end in 104 minutes; at 0.4 m it ends in 8-9 (8 times fewer
# positions, 8 times fewer voxels a frustum). See docs/results.md.
name: statue
camera:
  width: 640
  height: 480
  fx: 525.0
  fy: 525.0
  cx: 319.5
  cy: 239.5
  depth_range: [0.5, 8.0]     # metres along the optical axis
  coverage_range: 8.0         # faces count only nearer than this
camera_to_body:
  translation: [0.2, 0.0, 0.0]    # 0.2 m ahead of the body centre
  rotation_rpy_deg: [0, 0, 0]     # looking straight ahead
voxel_size: 0.4
lattice_spacing: 0.8
yaws:
  count: 16
body:
  shape: cylinder
  radius: 0.3
  height: 0.2
motion:
  speed: 1.5                  # m/s
  yaw_rate_deg: 90            # deg/s
  vertical_moves: true        # climb and descend: the structure is 37 m tall
  max_step: 2
coverage:
  theta_max_deg: 70
  min_pixels: 16
sensor_model:                 # the simulator's beam model (not used by the tables)
  sigma: 0                    # m: least band behind a return; the band also follows --noise (docs/sim.md)
  p_occupied: 0.7
  p_free: 0.4
  clamp: [0.1192, 0.971]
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
  finish_min_faces: 3         # ... until no sampled state sees this many unobserved good faces (3 faces of 0.4 m: the
                              # 0.5 m2 of the reference's 50 faces of 0.1 m; with 50, runs ended at 89-93 % of the observable faces)
  far_goals: true             # coverage: after exploration, fly to states that see unknown space from afar (false: the paper)
  far_min_gain: 50            # ... that see more than this many unknown voxels
