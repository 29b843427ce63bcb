# All finger handles at one instant (topic /paper/handles).
#
# header.stamp is the time the poses are meant for; header.frame_id the world
# frame of the target poses. A handle that is absent from a message keeps its
# previous state; send grip = false to release it.
std_msgs/Header header

# Producer's frame counter (script: keyframe sample index; teleop: key count).
uint64 sequence

Handle[] handles
