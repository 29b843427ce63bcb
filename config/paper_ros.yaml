# ROS 2 parameters of the paper_ros nodes, with their defaults.
# Use: paper-ros node NAME --ros-args --params-file config/paper_ros.yaml -p ...
paper_script:
  ros__parameters:
    scenario: ""              # scenario YAML (required)
    rate: 0.0                 # Hz; 0 = the scenario's rate
    lockstep: false           # publish only on step() (harness)
    loop: false
    wait_for_subscribers: 0
    stamp_origin: zero        # zero: stamps are scenario time; clock: node clock + scenario time
    frame_id: world

paper_teleop:
  ros__parameters:
    rate: 30.0                # Hz between key presses
    step: 0.005               # m per move key
    turn: 0.1                 # rad per rotate key
    frame_id: world

paper_recorder:
  ros__parameters:
    output: ""                # .mcap path (required)
    prefix: /paper/           # record every topic under it unless 'topics' is given
    flush_interval: 0.5       # s: the most a killed recorder can lose
    compression: zstd         # zstd, lz4 or none
    chunk_size: 1048576       # bytes
    discovery_period: 0.1     # s between graph polls
    diagnostics_period: 1.0   # s between /diagnostics reports

paper_replay:
  ros__parameters:
    bag: ""                   # .mcap path (required)
    rate: 1.0                 # pace factor; 0 = as fast as possible
    lockstep: false
    loop: false
    wait_for_subscribers: 0

paper_simulation:
  ros__parameters:
    # The sheet: a width x height rectangle, or a scenario's sheet.
    scenario: ""
    width: 0.10                # m
    height: 0.10               # m
    lockstep: false            # one step per handle message (harness, replays)
    rate: 0.0                  # steps per second in timer mode; 0 = 1/frame_dt
    frame_id: world
    markers_rate: 0.0          # MarkerArrays per simulated second (0: every frame); none while nobody subscribes
    workspace_bound: 2.0       # m: handle positions farther from the origin are rejected
    max_handle_speed: 20.0     # m/s: faster handle jumps are rejected
    diagnostics_period: 1.0    # s between /diagnostics reports (and at once on a fault)
    # Sheet core (paper_ros/sheet/config.py; SI units, thesis defaults)
    rho_bound: 120.0
    rho_int: 6000.0
    theta0: 0.01
    theta_low: 0.001
    theta_high: 0.01
    l_paper: 0.1
    eps_blaschke_frac: 0.005
    eps_c: -1.0                # < 0: the paper's (printer 0.001, paper_ros/material.py)
    sigma: -1.0                # m; < 0: the paper's (printer 0.001, writing 0.01)
    theta_rest: 0.39269908169872414
    damage: 10.0
    # Geometric layer S_G (Ch. 2); false: physics alone on a fixed mesh
    geometric: true
    rho_coarse: 30.0
    max_remesh: 4
    ruling_compression: 0.005
    align_tolerance: 0.2
    isometry_iterations: 8
    isometry_weight: 0.01
    debug_invariants: false
    paper: printer
    stretch_scale: 0.1
    bend_scale: 1.0
    gravity: -9.81
    damping: 2.0
    frame_dt: 0.016666666666666666
    substeps: 1
    newton_iterations: 40
    newton_tolerance: 1.0e-06
    exact_hessian: false       # Newton: exact stretching Hessian where positive definite, else projected
    exact_tail: 0.0            # m: ... and also once its steps are under this (1e-5 ends the slow tail)
    newton_chord_every: 8      # in the slow tail (full steps under newton_chord_below) a fresh factor every 8 iterations,
    newton_chord_below: 2.0e-05  # m  ... the iterations between reuse it (chord Newton; 1: every iteration)
    grip_radius: 0.015         # m: a finger presses its tangent plane through the vertices this near (0: it pinches)
    max_substep_halvings: 3
    energy_jump: 1000.0
    max_mean_strain: 0.25      # a step stretching the sheet more than this on average is rolled back
    table: true
    table_height: 0.0
    friction: 0.4
    contact_thickness: 0.0005
    contact_stiffness: 2000.0
    self_collision: true
    edge_contact: false        # edge–edge pairs in the self-contact barrier too
    collision_check: true      # no step takes a vertex through a triangle or an edge through an edge
    # Tearing (Ch. 3); with geometric: true it is coupled with the crumpling layer (Sec. 3.3.3)
    mode: sheet                # sheet, or two_hand: the procedural two-hand tear of Sec. 3.2
    two_hand_c: 0.02           # m/rad, C of Eq. 3.1 in the two-hand mode
    tearing: false
    tear_c: 4.0                # N, C of E_f = C * T_fibers * d_p
    tear_ref_length: 0.009     # m: E_r is read at this ring size, whatever S_P's triangles there (0: as they are)
    tear_damage: 0.5           # D: d_p at a tear's tip
    tear_speed: 0.004          # m/N, V: the tip advances V * E_r per frame ...
    tear_max_step: 0.004       # m ... at most this much
    tear_force_radius: 0.04    # m: a running tear's theta and direction come from the pulls within this of its tip (0: its own triangles')
    tear_snap: 0.1             # a step passes through a vertex closer than this x the edge length
    eps_a: 0.1                 # rad: an outline corner sharper than pi + eps_a inward is a candidate
    tear_gap: 0.0001           # m, width of a tear's notch in the pattern (geometric layer on)
    max_tears: 4               # tears propagating at once (one idle for 30 frames does not count)
    fiber_pixel: 0.00025       # m, resolution of T_fibers and of the detail paths
    fiber_scale: 0.002         # m, feature size of the fibre noise
    fiber_blend: 0.5           # p of Eq. 3.2
    fiber_contrast: 0.5        # T_fibers spans [1 - contrast, 1] in E_f
    fiber_band: 0.001          # m, width of the stress field G_t
    fiber_lip_tolerance: 0.00015  # m, drawn lips follow the detailed path within this (0: S_P's coarse cut)
    seed: 0
    # Sound events (paper_ros/sound/config.py, Sec. 4.3.2)
    sound: true                # publish /paper/sound_events every frame
    grid_spacing: 0.005        # m, pattern grid for the mean curvature
    crumple_threshold: 5.0     # 1/m, |dH| at a sign change that makes a crumpling event
    friction_min_speed: 0.002  # m/s, slower contact patches are silent
    a_max: 0.5                 # rad, ridges sharper than this stop vibrations

paper_audio:
  ros__parameters:
    # Synthesis (paper_ros/sound/config.py, Sec. 4.3.3-4.4)
    sample_rate: 44100
    chunk_size: 1024           # samples per channel per AudioChunk
    spectrum_size: 2048        # M of the friction iFFT; hop M/2
    channels: 1                # 1 mono, 2 stereo
    sample_format: F32LE       # or S16LE
    bank: ""                   # sound-bank directory; empty: the synthesized default bank of `paper`
    paper: printer             # paper preset of that default bank: set it to the simulation's paper
    crumple_gain: 1.0
    friction_gain: 1.0
    tear_gain: 1.0
    master_gain: 0.5
    max_voices: 1024           # crumpling units at once; the quietest new ones are dropped
    max_unit_gain: 8.0         # a unit's gain from its event amplitude saturates here
    limiter: true              # peak limiter on the mix (threshold 0.9, 50 ms release)
    tear_alpha: 100.0          # alpha of the r^alpha tear crackle
    tear_ref_speed: 0.1        # m/s of tear speed at gain 1, pitch 1
    # Spatialization (Sec. 4.3.4)
    listener: [0.05, -0.45, 0.3]     # m
    listener_right: [1.0, 0.0, 0.0]  # towards the right ear
    ear_distance: 0.18         # m (stereo)
    table_reflection: true
    table_height: 0.0          # m
    # walls: [px, py, pz, nx, ny, nz, ...]   (none by default)
    speed_of_sound: 343.0      # m/s
    reference_size: 0.05       # m
    reference_distance: 1.0    # m
    seed: 0
    # The node
    wav_path: ""               # also write a 16-bit WAV
    diagnostics_period: 1.0    # s between /diagnostics reports
    playback: false            # live output through sounddevice (pip install .[playback])
    reliable: false            # reliable QoS instead of sensor data (lossless recording)
    frame_id: world
