# A production cell, as an example to copy and adapt (docs/daemon.md lists
# every key, its default, range and unit): the real camera and arm drivers
# on shared memory, realtime enforced, DDS on the cell network, tight
# limits. `softgraspd --config FILE --check-config` validates a copy before
# it goes live; it also has Cyclone check dds.config_file, so on a host
# without the cell network's interface it fails until the XML names one the
# host has (config/dds/cell-production.xml says what to change).
name: production_example
description: Example production cell (one arm), realtime enforced, DDS on the cell network.
scene: ../scenes/liver.yaml        # the organ model of this cell
loop_rate_hz: 1000                 # Hz
mesh_origin_in_cell_m: [0, 0, 0]   # m: measure it for the cell (a translation)

channels:
  key_points: keypoints
  cloud: cloud
  arm_state: [arm_state]
  gripper_command: [gripper_command]
  shm_group: softgrasp             # the drivers' and the daemon's group (systemd/softgrasp.sysusers)

safety:
  max_gripper_speed_m_s: 0.01      # m/s
  max_step_m: 0.0                  # m per tick; 0 = speed x period (10 um at 1 kHz)
  max_displacement_m: 0.03         # m from the grasp point at closing
  workspace_min_m: [-0.15, -0.12, -0.05]  # m, cell frame: the organ's box with a margin
  workspace_max_m: [0.15, 0.12, 0.10]
  max_grasp_force_n: 3.0           # N, predicted |lambda_g|
  # Tight: a few periods of each producer. The camera publishes at 30 Hz
  # (33 ms): 3 frames missed -> hold. The arm driver at 1 kHz: 20 periods
  # without a state -> fault (the arm's own watchdog stops it sooner). These
  # need a realtime host (PREEMPT_RT, isolated CPUs): on a loaded VM a
  # whole-machine stall of 40 ms would fault the cell (mock_liver.yaml has
  # the development values).
  observation_timeout_s: 0.1       # s: older observation -> hold
  arm_state_timeout_s: 0.02        # s: older arm state -> fault
  max_consecutive_overruns: 5      # more in a row -> fault, watchdog not petted

control:
  convergence_tolerance_m: 0.001   # m (e_f)
  stall_window_s: 2.0              # s
  stall_min_decrease: 0.01         # relative
  approach_speed_m_s: 0.01         # m/s
  default_method: exact
  linearisation: rest

realtime:
  policy: enforce                  # no realtime, no start (exit 3)
  priority: 80                     # SCHED_FIFO of the loop thread
  cpu: 1                           # an isolated CPU (isolcpus / cpuset)
  mlockall: true
  factorization_priority: 40       # below the loop
  spin_before_release_us: 0        # bare metal / PREEMPT_RT: sleep to the release

dds:
  config_file: ../dds/cell-production.xml  # the cell network (edit its address)
  domain_id: 0
  topic_prefix: softgrasp
  stats_period_s: 1.0              # s
