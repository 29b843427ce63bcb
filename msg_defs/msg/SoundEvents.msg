# Every sound event of one simulation frame (topic /paper/sound_events),
# published once per frame, empty when nothing sounds, so that the audio node
# can keep its stream tied to simulation time.
std_msgs/Header header

# Simulation frame index and frame duration (seconds).
uint64 frame
float64 frame_dt

SoundEvent[] events
