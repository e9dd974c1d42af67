# metroloc defaults: every key a stage understands, with its default value and its unit.
# This file is also the schema: a config file or --set may only set keys that exist here, with a
# value of the same kind (number, integer, boolean, string, list). See docs/RUN_FOLDER.md.
#
# Layers, later wins: this file < RUN/config.yaml < --config FILE ... < --set key.path=value ...
# Each stage reads its own section; a change in a section reruns that stage and what depends on it.

ingest:
  # Reject a recording whose stamps go backwards by more than this (clock jump), seconds.
  max_backward_jump_s: 0.001
  # Report a gap when consecutive messages of a sensor are further apart than this many periods.
  gap_factor: 3.0
  # Report a clock jump when, between consecutive messages, the header stamp steps by more than
  # this much more or less than the bag record time, seconds.
  clock_jump_s: 0.5
  # Warn when a sensor's measured rate differs from its rig rate_hz by more than this fraction.
  rate_tolerance: 0.1
  # Warn when header stamps and bag times differ by more than this on average (sensor clock), seconds.
  stamp_offset_warn_s: 1.0
  # Warn when a LiDAR point's time lies outside [-this, sweep_s + this] of its frame, seconds.
  point_time_tolerance_s: 0.01
  # Events (gaps, duplicates, saturated samples, ...) listed per kind and sensor in report.json.
  max_listed_events: 20

odometry:
  # lio | vio | fused (the paper's MetroLIO, MetroVIO and MetroLoc columns; fused: both, with the
  # IMU-centric fusion of odometry.fused, docs/ODOMETRY.md).
  mode: lio
  # Sliding window: states (LiDAR frame ends) solved together; older ones are marginalised.
  window_frames: 5
  # Plane features: world voxel edge, metres; fewest points; flatness (sqrt of the smallest
  # eigenvalue, metres); most planes per frame (the best-supported are kept).
  plane_voxel_m: 0.5
  min_plane_points: 12
  max_plane_thickness_m: 0.035
  max_planes: 1200
  # Line features (rails, edges): world voxel edge, metres; largest spread across the line, metres.
  line_voxel_m: 2.0
  max_line_spread_m: 0.03
  use_rails: true
  # Depth-continuous edges (plane intersections in small voxels, lidar/edge_extractor.h) as line features.
  use_edges: true
  # Weights: point noise of plane clusters, metres, and the most points a cluster counts as
  # (points of one voxel are not independent); line offset (metres) and angle (radians) sigmas.
  plane_sigma_m: 0.03
  max_effective_points: 20.0
  # Weight of the clusters' second-order (thickness) part in the plane residual (1: BALM's form).
  plane_thickness_weight: 1.0
  line_sigma_offset_m: 0.02
  line_sigma_angle_rad: 0.01
  # Matching with the IMU-predicted pose (the paper: lines 10 deg / 0.5 m, planes 5 deg / 0.25 m).
  line_match_angle_deg: 10.0
  line_match_distance_m: 0.5
  plane_match_angle_deg: 5.0
  plane_match_distance_m: 0.25
  # A plane within this angle of parallel to the vehicle's x axis (lining, walls, floor) gives no
  # along-track constraint: its normal is made exactly perpendicular (docs/ODOMETRY.md). 0: off.
  plane_parallel_angle_deg: 0.0
  # Levenberg-Marquardt iterations per solve; matching rounds per frame.
  max_iterations: 8
  match_rounds: 2
  # A map voxel stops taking points once it has this many (an anchor that no longer follows the estimate).
  map_voxel_max_points: 400.0
  # The local map keeps features within this distance of the vehicle, metres.
  map_radius_m: 150.0
  # Degeneracy: a pose direction whose LiDAR information is below this is degenerate and left to
  # the IMU (position: 1/m^2, 2e4 = 7 mm sigma; rotation: 1/rad^2, 1e4 = 0.01 rad sigma). A tunnel's
  # along-track information is a few thousand and biased (docs/ODOMETRY.md): it goes to the IMU.
  degenerate_position_information: 20000.0
  degenerate_rotation_information: 10000.0
  # Added to each solved frame's LiDAR pose covariance: its error relative to the truth is shared
  # with the frames that see the same map, not independent (docs/ODOMETRY.md). Metres, radians.
  lidar_sigma_floor_m: 0.0
  lidar_sigma_floor_rad: 0.0
  # Share of the marginalization prior's information kept at each marginalization (1: all): a
  # fading memory, because the LiDAR constraints come from a map that drifts with the estimate.
  prior_decay: 1.0
  # Whether a frame's LiDAR constraint includes roll and pitch (false: gravity and the gyros keep
  # them; the map's tilt drifts as it is rebuilt, docs/ODOMETRY.md).
  lidar_constrains_tilt: false
  # LiDAR range noise (1 sigma, metres) removed from the plane clusters' scatter; < 0: rig.yaml's
  # lidar.range_noise_m, else 0.02.
  range_noise_m: -1.0
  # Write odometry/features.bin (the per-frame point clusters refinement uses).
  write_features: true
  # A segment of the run (mode lio; docs/ODOMETRY.md, "Segments"; scripts/odometry_segments.py
  # prepares and joins them): from start_s to end_s, seconds after the first IMU reading (end_s 0: to
  # the end). start_s 0 starts at rest from the RTK fixes, as a whole run; start_s > 0 starts from
  # start_state, a metroloc.odometry_start_state/1 file (pose, velocity, biases and their sigmas, the
  # georeference of their frame; a path relative to the run folder), carried by the IMU to the
  # segment's first LiDAR frame end.
  segment:
    start_s: 0.0
    end_s: 0.0
    start_state: ""
  # MetroVIO (mode vio, docs/ODOMETRY.md): the point front end (VINS-Mono's tracker) and the
  # visual-inertial sliding window with LiDAR depth.
  vio:
    # Tracked points: most per image, least distance between new corners (px), fewer tracked than
    # min_tracked reports the image; fundamental-matrix RANSAC threshold (px on a 460 px focal, as
    # VINS-Mono); KLT forward-backward check (px); CLAHE contrast equalisation (dark tunnels).
    max_points: 150
    min_distance_px: 30.0
    # Detect new corners only when at least this many of max_points are missing.
    min_missing_to_detect: 15
    # Lucas-Kanade window, px (VINS-Mono: 21; 15 is 2-4 ms cheaper, 21 more accurate: docs/ODOMETRY.md), on 3 pyramid levels.
    klt_window_px: 15
    min_tracked: 20
    ransac_threshold_px: 1.0
    max_backtrack_error_px: 0.5
    equalize: true
    # Window of image states (VINS-Mono: 10); reprojection sigma (px) and Cauchy loss scale on the
    # whitened residual; Levenberg-Marquardt iterations per image.
    window_frames: 10
    pixel_sigma_px: 1.5
    cauchy_whitened: 1.0
    max_iterations: 4
    # A feature whose reprojection error exceeds this after a solve is removed (px).
    outlier_px: 3.0
    # Parallax (deg) needed to triangulate a feature that has no LiDAR depth.
    min_triangulation_deg: 1.0
    # LiDAR depth for the tracked points: the latest de-skewed LiDAR frame projected into the image;
    # depth from a plane fitted to the projected points within the radius (px), at least
    # depth_min_points, plane rms at most depth_max_plane_rms_m; its prior sigma is
    # lidar_depth_sigma_m + lidar_depth_sigma_rel x depth.
    use_lidar_depth: true
    # Every n-th LiDAR point is de-skewed and projected (1: all; the 0.16 deg raster is denser than
    # the camera's pixels).
    lidar_point_stride: 1
    depth_search_radius_px: 4.0
    depth_min_points: 4
    depth_max_plane_rms_m: 0.03
    lidar_depth_sigma_m: 0.05
    lidar_depth_sigma_rel: 0.01
    # Line features (PL-VINS; vision/line_tracker.h, odometry/line_factors.h, docs/ODOMETRY.md):
    # LSD segments at least min_length_px long, detected (on the image scaled by lsd_scale) when at
    # least min_missing_to_detect of max_lines are missing, tracked by KLT along the segment; a
    # line is triangulated once its anchor's and newest viewing planes are min_triangulation_deg
    # apart, or from the LiDAR (lidar_depth): depth_samples points along its segment, at least 3
    # of them with a depth, on a 3-D line within depth_max_rms_m (m), then with a prior on its
    # endpoints' depths (sigmas as the points'); a line with an endpoint farther than outlier_px
    # from it after a solve is removed.
    lines:
      enabled: false
      max_lines: 40
      min_missing_to_detect: 10
      min_length_px: 40.0
      lsd_scale: 0.5
      min_triangulation_deg: 2.0
      lidar_depth: true
      depth_samples: 7
      depth_max_rms_m: 0.05
      outlier_px: 3.0
  # The IMU odometry of the fused mode (odometry/imu_centric_fuser.h): its window of states at the
  # LiDAR frame ends and iterations; the LIO relative constraint's covariance: this share of the
  # two frames' LiDAR pose covariances summed (consecutive frames share the map's error, which
  # cancels in their relative motion; docs/ODOMETRY.md), plus a floor (metres, radians); the VIO
  # relative constraint's sigmas
  # (translation: vio_sigma_m + vio_sigma_per_m x distance travelled, per axis; rotation, radians);
  # the velocity sigma of the IMU prediction fed back to LIO and VIO (feedback: whether it is);
  # how long past a LiDAR frame the fusion waits for the VIO (seconds; after that, without it).
  fused:
    window_states: 10
    max_iterations: 6
    # dense: our own dense Levenberg-Marquardt over the window (odometry/dense_window_solver.h);
    # ceres: Ceres's, sparse normal Cholesky (docs/BENCHMARKS.md "The IMU odometry update").
    solver: dense
    # Levenberg-Marquardt's first trust region (Ceres's default 1e4 takes five or six damped
    # steps where one Gauss-Newton step is right; over twelve seeds 1e10 is also the more accurate,
    # docs/BENCHMARKS.md "The IMU odometry update").
    initial_trust_region: 1.0e10
    lio_relative_variance_share: 0.01
    lio_sigma_floor_m: 0.0001
    lio_sigma_floor_rad: 0.00002
    # The LIO relative constraint's covariance from the two frames' LiDAR covariances: share: the
    # share above of their sum; correlated: their errors correlated by 1 - share but of unequal
    # size, which adds the part that cannot cancel where one frame is better constrained than the
    # other (docs/ODOMETRY.md "Unequal LiDAR errors").
    lio_relative_model: correlated
    vio_sigma_m: 0.005
    vio_sigma_per_m: 0.01
    vio_sigma_rad: 0.002
    prediction_velocity_sigma_m_s: 0.02
    # The VIO's consistency gate: a VIO constraint whose squared whitened residual (6 degrees of
    # freedom) at the window's solution exceeds this is dropped, and the window solved without it
    # (22.46: chi-square 99.9 %; 0: no gate). The VIO's sigmas above are a model, and a VIO lost
    # in the dark still calls itself visually constrained (exp3 seed 112, docs/ODOMETRY.md).
    vio_gate_chi2: 22.46
    # After this many fused states in a row whose VIO constraint the gate dropped, the VIO starts
    # again from the fused state (0: never): a VIO that has left the track does not find it again.
    vio_restart_after: 10
    # After each solve, move the window back rigidly (a rotation about the vertical and a shift)
    # so that its oldest state keeps its position and yaw, which nothing in the window but the
    # marginal prior observes (VINS-Mono's re-anchoring). It stops the window sliding under the
    # prior's pull (exp1 seed 112: a 0.23 m jump) but also the smoother's useful corrections of
    # the position (demo seeds: 0.039 m ATE against 0.022 m without it). docs/ODOMETRY.md "Window slides".
    hold_gauge: false
    feedback: true
    # The feedback's weight in each estimator: the prediction's information times this (0: none
    # to that estimator). The estimators already hold their own IMU factors, so the prediction
    # counts the IMU a second time (docs/ODOMETRY.md, "feedback"). With feedback_scale_lio 0 the
    # LIO inside the fused run is the LIO alone, bit for bit (odometry/lio_frames.tum); measured
    # in session 15 and not the default: worse on 5 of 7 fresh runs (docs/ODOMETRY.md "The LIO's
    # feedback, measured").
    feedback_scale_lio: 0.1
    feedback_scale_vio: 0.1
    vio_wait_s: 1.0
    # LIO constraints from each of the last this many fused states to the new one (1: consecutive
    # frames only; more: the LIO's motion over longer spans, all registered to the same map).
    lio_span_states: 9
    # Zero-motion constraints (relative pose identity, these sigmas) between consecutive states
    # where the vehicle stood still: every wheel speed in the interval at or below
    # standstill_wheel_speed_m_s and the IMU as quiet as its white noise (sample variance at most
    # standstill_imu_variance_ratio times the noise's, accelerometer and gyroscope). Without a
    # wheel odometer (ingest/wheel.bin), none. docs/ODOMETRY.md "Standstill".
    standstill: true
    standstill_wheel_speed_m_s: 0.001
    standstill_imu_variance_ratio: 2.0
    standstill_sigma_m: 0.001
    standstill_sigma_rad: 0.0001
    # and a zero-velocity factor on each such state, m/s.
    standstill_velocity_sigma_m_s: 0.002

refine:
  # Use the wheel odometer as a speed factor with an estimated scale.
  use_wheel_odometer: false
  # Outer rounds of landmark re-association and solving.
  outer_rounds: 4
  # Levenberg-Marquardt iterations per outer round (a round stops earlier when it converges).
  max_iterations: 40
  # A round converges when an iteration lowers the cost by less than this fraction of it (Ceres'
  # function_tolerance).
  function_tolerance: 1.0e-7
  # Levenberg-Marquardt's first trust-region radius in each round (1 / the damping mu; Ceres'
  # default is 1e4). The damping is mu diag(J'J), and diag(J'J) at a keyframe is its landmarks'
  # information: a slow deformation of a long run (the along-track drift of a degenerate tunnel),
  # which only the IMU's small curvature resists, is held back unless mu is far below that ratio.
  # 1e12 starts each round as Gauss-Newton; a failed or poor step shrinks the radius as usual.
  # exp3 seed 7: 8.07 m -> 4.10 m georeferenced; exp2 seeds 108-110 unchanged (docs/REFINE.md).
  initial_trust_region_radius: 1.0e12
  # Linear solver, both on SuiteSparse CHOLMOD: sparse_schur (landmarks eliminated first, the
  # keyframes' reduced system factored) or sparse_normal_cholesky (the whole normal equations).
  # The same solution; the Schur form was 10x faster per iteration on exp2 (docs/REFINE.md).
  linear_solver: sparse_schur
  # Without an RTK fix the refinement stops with an error; true: refine in the odometry's own
  # frame (its first pose held), not georeferenced.
  allow_unanchored: false
  # A LiDAR frame is a keyframe when the vehicle moved this far (m) or this long (s) passed since
  # the last keyframe: at speed every frame is one, at rest one a second.
  keyframe_min_distance_m: 0.3
  keyframe_max_interval_s: 1.0
  # Landmarks: plane clusters grouped by the world voxel of their centroid (m), rails in pieces (m).
  plane_voxel_m: 0.5
  rail_voxel_m: 2.0
  # Keyframes that must see a landmark for it to be used.
  min_observations: 3
  # A landmark keeps the observations of at most this many consecutive keyframes (around the
  # median of those that saw it; 0: all): the normal equations' fill is the band of keyframes that
  # share landmarks, so this bounds the solver's time and memory per keyframe.
  max_landmark_span_keyframes: 30
  # A merged plane landmark thicker than this (m, sqrt of its smallest eigenvalue) is not a plane;
  # a merged rail piece wider than this (m) is not a line.
  max_plane_thickness_m: 0.04
  max_rail_spread_m: 0.05
  # A merged plane narrower than this (m, sqrt of its middle eigenvalue) is a strip, not a plane:
  # its normal could turn about the strip unseen (and the covariance would be rank-deficient).
  min_plane_extent_m: 0.05
  # An observation this far (m) from its landmark, or turned this much (deg), is an outlier.
  outlier_distance_m: 0.15
  outlier_angle_deg: 10.0
  # A plane landmark whose normal is within this angle (deg) of perpendicular to the track (the
  # tunnel's lining, walls and floor) keeps its normal exactly perpendicular to it, so it says
  # nothing about where along the track the keyframes are: what such planes seem to say about it
  # comes from the curvature in their voxels seen from changing viewpoints, and is biased. 0: off.
  plane_parallel_angle_deg: 0.0
  # Plane observations farther than this (m) from the LiDAR are not used; 0: all. Far lining is
  # seen at grazing incidence, where its relief (grooves, bolt pockets) hides a different part of
  # each voxel from each viewpoint; the LiDAR always looks forward, so the error has one sign and
  # shrank the refined run along the track by 0.17 % (docs/REFINE.md).
  max_plane_range_m: 8.0
  # Edges (depth-continuous edge pieces): an observation joins the edge landmark whose line passes
  # within this distance (m) and angle (deg) of it; a merged edge wider than max_edge_spread_m is
  # not a line. Across the track they are what says where along it the vehicle is.
  use_edges: true
  edge_match_distance_m: 0.05
  edge_match_angle_deg: 10.0
  max_edge_spread_m: 0.03
  # Per-point sigma (m) of plane and rail points, effective points per observation (the points of
  # one voxel share its surface: not independent), weight of a cluster's thickness part.
  plane_sigma_m: 0.03
  rail_sigma_m: 0.02
  edge_sigma_m: 0.03
  max_effective_points: 20.0
  thickness_weight: 1.0
  # Huber threshold on a LiDAR residual block's whitened norm.
  huber_whitened: 3.0
  # RTK fixes: used when their horizontal sigma is at most this (m); their covariance is scaled
  # by gnss_sigma_scale squared.
  gnss_max_fix_sigma_m: 0.1
  gnss_sigma_scale: 1.0
  # RTK errors (multipath, what differencing leaves of the atmosphere) are correlated over tens of
  # seconds: this share of each fix's variance is a first-order Gauss-Markov error with this time
  # constant (s), estimated per fix; 0: the fixes are independent.
  gnss_correlated_fraction: 0.5
  gnss_correlation_s: 20.0
  # Prior sigma of the IMU biases at the start (around zero: the start alignment's estimate comes from
  # the readings at rest the IMU factors already hold, and errs by noise / sqrt(rest)): the turn-on spread of
  # a STIM300-class IMU (accelerometer 0.2 mg, gyro 1 deg/h). The accelerometer's sets how well the
  # tilt is known (a horizontal bias and a tilt look the same to it): 2e-3 m/s^2 is 0.2 mrad.
  accel_bias_prior_sigma_m_s2: 0.002
  gyro_bias_prior_sigma_rad_s: 5.0e-6
  # Wheel odometer factor: speed sigma (m/s) and the prior sigma of its scale around 1.
  wheel_sigma_m_s: 0.05
  wheel_scale_sigma: 0.02
  # Marginal position covariance for every n-th keyframe (interpolated between); 0: none.
  uncertainty_every: 1
  # Re-de-skew the odometry's point clusters with the refined velocity and gyro bias before each
  # outer round after the first: the odometry's de-skew carries its bias error into every sweep,
  # and the same twist in every frame reads as a heading drift (docs/REFINE.md).
  redeskew: true

export:
  # Voxel leaf of the exported map, metres: one map point per occupied voxel (docs/EXPORT.md).
  voxel_leaf_m: 0.02
  # Projected CRS: "utm" (zone chosen from the origin), "utm:50N", or a Transverse Mercator
  # "tm:lon_0=114.35,lat_0=30.5,k_0=1,x_0=50000,y_0=0" (docs/EXPORT.md).
  crs: "utm"
  # Heights: "" ellipsoidal (WGS 84), or a GeographicLib geoid model (egm96-5, egm2008-1, ...)
  # whose data file is installed (geographiclib-get-geoids).
  geoid: ""
  # Formats to write: any of las, draco, vdb.
  formats: [las, draco, vdb]
  # Tiles along the line: chainage (path length of the refined trajectory) per tile, metres, and
  # the overlap each tile has with its neighbours on each side (marked as overlap in LAS), metres.
  tile_length_m: 100.0
  tile_overlap_m: 2.0
  # LiDAR returns farther than this from the sensor are not mapped (grazing, sparse), metres;
  # nearer than min_range_m neither (the vehicle itself).
  max_range_m: 40.0
  min_range_m: 1.0
  # A point whose time falls where the trajectory has no pose within this (a hole) is dropped, s.
  max_pose_gap_s: 0.05
  # Outlier filters on the voxels: radius (fewer than radius_min_neighbors other voxels within
  # filter_radius_m: removed; 0 neighbours: off) and statistical (mean distance to the
  # statistical_k nearest voxels above mean + statistical_std_ratio standard deviations: removed;
  # k 0: off). docs/EXPORT.md.
  filter_radius_m: 0.1
  radius_min_neighbors: 2
  statistical_k: 8
  statistical_std_ratio: 3.0
  # Class 10 (rail) for voxels most of whose points the odometry found on the rails
  # (odometry/rail_points.bin); false, or no such file: every point class 1 (unclassified).
  classify_rails: true
  # Draco: largest (3-D) position error from quantization and float32, metres; compression level 0-10.
  draco_max_error_m: 0.001
  draco_compression_level: 7
  # OpenVDB: voxel edge of the point data grid, metres (the density grid uses voxel_leaf_m).
  vdb_point_voxel_m: 0.2
  # Camera colour (when rig.yaml has a camera and ingest/ its images): each point takes the mean
  # colour of the images of its sweep that see it, a voxel the mean of its coloured points; false:
  # no colour (LAS point format 6). Occlusion: a depth buffer of the sweep's LiDAR points in blocks
  # of colour_block_px pixels; a point more than colour_depth_tolerance_m (or 3 % of its depth)
  # behind its block's nearest point is hidden. docs/EXPORT.md.
  camera_colour: true
  colour_block_px: 8
  colour_depth_tolerance_m: 0.1
  # Memory the voxel grids and filters keep for reuse once freed, MiB (0: none): a fresh page
  # costs the kernel's zeroing and a virtual machine's host fault, a third of the voxelization's
  # time; the stage's peak memory can grow by up to this much (docs/EXPORT.md).
  page_cache_mb: 1024

evaluate:
  # Completeness: share of the true surface within this distance of some map point, metres.
  completeness_radius_m: 0.05
  # Completeness counts only the true surfaces the LiDAR could see: from one of its poses, inside
  # its field of view, unoccluded, no farther than this, metres, ...
  completeness_reach_m: 20.0
  # ... and seen no more grazing than this from the surface normal, degrees.
  completeness_max_incidence_deg: 80.0
  # Surface samples for completeness, per square metre (16: a 25 cm spacing).
  completeness_sample_density_per_m2: 16.0
  # Map points farther than this from every true surface count as outliers (distance unknown), metres.
  map_search_radius_m: 0.5
  # RPE of each trajectory against the truth: consecutive pose pairs this much path apart, metres.
  rpe_delta_m: 10.0
  # The along/cross/vertical error series in report.json: one value (the mean) per this much
  # chainage, metres.
  chainage_step_m: 1.0
  # Rail extraction recall: the own track's rail points up to this far ahead of the vehicle along
  # the line, metres (the paper's 15 m per rail).
  rail_reach_m: 15.0

report:
  # Title of the report page; empty: the run folder's name.
  title: ""
  # Cross-sections of the map: one every this much distance along the refined trajectory (the
  # first at half of it), metres, at most max_sections of them.
  section_spacing_m: 200.0
  max_sections: 8
  # The top and plan views plot at most about this many of the map's points (every n-th of each tile).
  max_map_points: 400000

nightly:
  # scripts/nightly.sh (docs/OPERATIONS.md). Not a stage: a change here reruns nothing; a run's
  # config.yaml may set it too (a long run asking for more time).
  # The last stage a night brings up to date; the stages it needs come with it.
  final_stage: report
  # sbatch --partition and --account of every job; "": the cluster's default.
  partition: ""
  account: ""
  # Each stage's job: CPUs (sbatch --cpus-per-task, and the stage's --threads), memory (sbatch
  # --mem, Slurm's units: 500M, 8G) and time limit (sbatch --time: MM, HH:MM:SS or D-HH:MM:SS).
  # A stage records its peak memory and wall time in its manifest.json: size these from those.
  ingest:
    cpus: 2
    mem: "4G"
    time: "1:00:00"
  odometry:
    cpus: 4
    mem: "8G"
    time: "6:00:00"
  refine:
    cpus: 4
    mem: "16G"
    time: "4:00:00"
  export:
    cpus: 4
    mem: "16G"
    time: "2:00:00"
  evaluate:
    cpus: 2
    mem: "8G"
    time: "1:00:00"
  report:
    cpus: 1
    mem: "2G"
    time: "0:30:00"
