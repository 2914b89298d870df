# The development cell: the liver scene with the mock camera and arm drivers
# (or the test programs playing them) on shared memory, DDS on loopback
# only, and best-effort realtime, so it runs on development machines, in
# containers, on loaded 2-core VMs and in CI: the end-to-end tests run this
# file's limits unchanged. For a real cell start from production_example.yaml
# (tight limits, realtime enforced). docs/daemon.md documents every key, its
# default, its range and its unit.
name: mock_liver
description: Mock cell (mock camera + one mock arm) on the liver scene, DDS on loopback.
scene: ../scenes/liver.yaml        # a relative path is relative to this file
loop_rate_hz: 500                  # Hz
mesh_origin_in_cell_m: [0, 0, 0]   # m: the mesh's origin in the cell frame (a translation)

channels:                          # drivers/ipc shm channel names
  key_points: keypoints
  cloud: cloud
  arm_state: [arm_state]           # one per arm
  gripper_command: [gripper_command]
  shm_group: ""                    # "" = the daemon's own group

safety:
  max_gripper_speed_m_s: 0.01      # m/s
  max_step_m: 0.0                  # m per tick; 0 = speed x period
  max_displacement_m: 0.05         # m from the grasp point at closing
  workspace_min_m: [-0.25, -0.25, -0.1]  # m, cell frame (here = mesh frame; the liver: x -0.09..0.10,
  workspace_max_m: [0.25, 0.25, 0.25]    # m   y -0.075..0.075, z -0.032..0.048)
  max_grasp_force_n: 5.0           # N, predicted |lambda_g|
  # Generous on purpose: a loaded shared VM stalls whole for ~40 ms at
  # times (loop lateness max 42.7 ms seen), and with 50 ms / 100 ms such
  # stalls faulted 17 of 74 mock cycles ("arm state too old") though nothing
  # was wrong. A real arm driver at 1 kHz and camera at 30 Hz on a realtime
  # host need the tight values of production_example.yaml.
  observation_timeout_s: 0.3       # s: older observation -> hold
  arm_state_timeout_s: 0.3         # s: older arm state -> fault
  max_consecutive_overruns: 10     # more in a row -> fault, watchdog not petted

control:
  convergence_tolerance_m: 0.001   # m (e_f)
  stall_window_s: 2.0              # s
  stall_min_decrease: 0.01         # relative
  approach_speed_m_s: 0.02         # m/s
  default_method: exact
  linearisation: rest              # rest (the paper's) | secant (large deformations)

realtime:
  policy: best_effort              # enforce on a production cell
  priority: 80                     # SCHED_FIFO, 1..99
  cpu: -1                          # -1 = not pinned
  mlockall: true
  factorization_priority: 40       # SCHED_FIFO of the refactorisation thread; 0 = SCHED_OTHER
  spin_before_release_us: 0        # busy-wait before each release (VMs; docs/daemon.md); 0 = sleep

dds:
  config_file: ../dds/loopback.xml # Cyclone DDS XML (loopback only, multicast off)
  domain_id: 0
  topic_prefix: softgrasp
  stats_period_s: 1.0              # s
