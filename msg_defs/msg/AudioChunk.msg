# A chunk of PCM audio (topic /paper/audio), in the convention of the ROS 2
# audio packages (audio_common AudioInfo + AudioData, AudioStamped):
# interleaved samples in the typed array named by sample_format; the other
# arrays stay empty. Published with sensor-data QoS.
std_msgs/Header header

# Samples per second per channel, e.g. 44100.
uint32 sample_rate

# Number of interleaved channels (1 mono, 2 stereo).
uint8 channels

# GStreamer spelling: "F32LE" (float32_data) or "S16LE" (int16_data).
string sample_format

# Frames (samples per channel) in this chunk.
uint32 chunk_size

# Index of this chunk in the stream; gap-free streams count up by one.
uint64 sequence

float32[] float32_data
int16[] int16_data
