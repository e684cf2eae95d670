# The reference configuration with vertical moves: the same camera, body,
# 0.1 m voxels and 0.2 m lattice, and straight moves that climb and descend
# up to two lattice steps at a time, for buildings of more than one storey
# (excov-sim --world two-storey). Only the motion differs from
# reference.yaml.
name: reference-3d
camera:
  width: 640
  height: 480
  fx: 525.0
  fy: 525.0
  cx: 319.5
  cy: 239.5
  depth_range: [0.3, 4.0]     # metres along the optical axis
  coverage_range: 4.0         # faces count only nearer than this
camera_to_body:
  translation: [0.1, 0.0, 0.0]    # 0.1 m ahead of the body centre
  rotation_rpy_deg: [0, 0, 0]     # looking straight ahead
voxel_size: 0.1
lattice_spacing: 0.2
yaws:
  count: 16                   # integer-vector headings (1,0), (2,1), (1,1), (1,2), ...
body:
  shape: cylinder
  radius: 0.3
  height: 0.2
motion:
  speed: 1.0                  # m/s
  yaw_rate_deg: 90            # deg/s
  vertical_moves: true          # climb and descend (no pure vertical move: the lattice's rule)
  max_step: 2                 # straight moves to lattice points up to 2 steps away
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
  finish_min_faces: 50        # ... until no sampled state sees this many unobserved good faces
  far_goals: true             # coverage: after exploration, fly to states that see unknown space from afar (false: the paper)
  far_min_gain: 50            # ... that see more than this many unknown voxels
