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

paper_replay:
  ros__parameters:
    bag: ""                   # .mcap path (required)
    rate: 1.0                 # pace factor; 0 = as fast as possible
    lockstep: false
    loop: false
    wait_for_subscribers: 0
