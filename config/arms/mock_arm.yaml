# softgrasp-arm: the arm of the mock cell (config/cells/mock_liver.yaml), on
# the mock backend: a virtual CAN bus in the process with simulated CiA 402
# drives (docs/arm.md). A real arm: `can: {backend: socketcan, interface:
# can0}` and the arm's own kinematics, limits and node ids.
name: arm0

can:
  backend: mock             # mock | socketcan
  interface: can0           # socketcan only
  sync_period_s: 0.001      # s: SYNC and the driver's cycle (1 kHz)
  heartbeat_period_s: 0.05  # s: written to each drive's 0x1017 (whole ms)
  heartbeat_timeout_s: 0.15 # s: older heartbeat -> the drive is lost (fault)
  sdo_timeout_s: 0.1        # s: one SDO transfer at boot
  boot_timeout_s: 5.0       # s: NMT reset -> every drive in Operation enabled

# A UR5e-sized 6-axis arm, standard Denavit-Hartenberg parameters
# (Universal Robots' published values), one CiA 402 drive per joint.
joints:
  - {node: 1, dh: {a_m: 0.0,     alpha_rad: 1.5707963267948966,  d_m: 0.1625},
     limits: {lower_rad: -6.2831, upper_rad: 6.2831, speed_rad_s: 3.1416, acceleration_rad_s2: 10.0}}
  - {node: 2, dh: {a_m: -0.425,  alpha_rad: 0.0,                 d_m: 0.0},
     limits: {lower_rad: -6.2831, upper_rad: 6.2831, speed_rad_s: 3.1416, acceleration_rad_s2: 10.0}}
  - {node: 3, dh: {a_m: -0.3922, alpha_rad: 0.0,                 d_m: 0.0},
     limits: {lower_rad: -3.1416, upper_rad: 3.1416, speed_rad_s: 3.1416, acceleration_rad_s2: 10.0}}
  - {node: 4, dh: {a_m: 0.0,     alpha_rad: 1.5707963267948966,  d_m: 0.1333},
     limits: {lower_rad: -6.2831, upper_rad: 6.2831, speed_rad_s: 3.1416, acceleration_rad_s2: 10.0}}
  - {node: 5, dh: {a_m: 0.0,     alpha_rad: -1.5707963267948966, d_m: 0.0997},
     limits: {lower_rad: -6.2831, upper_rad: 6.2831, speed_rad_s: 3.1416, acceleration_rad_s2: 10.0}}
  - {node: 6, dh: {a_m: 0.0,     alpha_rad: 0.0,                 d_m: 0.0996},
     limits: {lower_rad: -6.2831, upper_rad: 6.2831, speed_rad_s: 3.1416, acceleration_rad_s2: 10.0}}

gripper:
  node: 7
  counts_per_m: 1.0e6       # drive units per metre of jaw opening
  open_m: 0.02              # m
  closed_m: 0.0             # m
  speed_m_s: 0.05           # m/s

base: {position_m: [0.0, -0.4, -0.1], rpy_rad: [0, 0, 0]}   # cell frame <- arm base
tool: {position_m: [0.0, 0.0, 0.15], rpy_rad: [0, 0, 0]}    # flange <- jaws

workspace: {min_m: [-0.25, -0.25, -0.1], max_m: [0.25, 0.25, 0.25]}   # m, the cell's box
command_timeout_s: 0.2      # s without a fresh command -> quick stop

channels:
  cell: mock_liver          # softgraspd's cell name
  arm_state: arm_state
  gripper_command: gripper_command

realtime: {policy: best_effort, priority: 70}   # below softgraspd's loop (80)

mock:                       # the simulated drives (backend mock)
  lag_s: 0.002
  # The jaws at (0, 0, 0.07) m in the cell, pointing down, above the liver
  # (IK of that pose from the UR5e's "home"; the daemon's start position).
  initial_joints_rad: [-1.910545, -1.761495, 2.182254, -1.991556, -1.570796, -1.910545]
  object_width_m: 0.004     # tissue between the jaws when they close
