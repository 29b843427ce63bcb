# Every sound event of one simulation frame (topic /paper/sound_events),
# published once per frame, empty when nothing sounds, so that the audio node
# can keep its stream tied to simulation time (Sec. 4.3.2, 4.4).
#
# Struct of arrays, as PaperMesh and sensor_msgs/PointCloud2 carry bulk data:
# E events and R resonators, one typed array per field, so that building and
# reading a frame takes a few array copies and no object per element.
std_msgs/Header header

# Simulation frame index and frame duration (seconds).
uint64 frame
float64 frame_dt

uint8 KIND_CRUMPLE = 0
uint8 KIND_FRICTION = 1
uint8 KIND_TEAR = 2
uint8 CONTACT_NONE = 0
uint8 CONTACT_TABLE = 1
uint8 CONTACT_SELF = 2

# ---- events, E of each (positions: 3 E)
# Kind of each event (KIND_*).
uint8[] kinds
# Crumple: sum of the mean-curvature changes |dH| over the event's grid nodes,
# each times its grid cell's area (metres); friction: mean sliding speed (m/s);
# tear: length torn this frame (metres). Non-negative.
float64[] amplitudes
# Where each event happened [x, y, z]*E (world frame, metres).
float64[] positions
# For friction events: what the sheet rubs against (CONTACT_*).
uint8[] contacts
# Tear events: tip speed (m/s); 0 otherwise.
float64[] tear_speeds
# Event i's resonators are rows resonator_offsets[i] .. resonator_offsets[i+1]-1
# of the arrays below (E + 1 entries, the first 0, the last R).
uint32[] resonator_offsets

# ---- resonators, R of each (centers, normals: 3 R): the surface pieces an
# event sets vibrating (Sec. 4.3.2-4.3.3).
# S_G region each resonator stands for (or the part of it up to a ridge).
uint32[] region_ids
# Mean ruling length l_r and total free curved border length l_c (metres);
# the sound bank is indexed by (l_r, l_c).
float64[] l_r
float64[] l_c
# Centre and unit normal [x, y, z]*R (world frame), used by the dipole
# spatialization (Sec. 4.3.4), and the size a: the radius of the disk of
# equal area, sqrt(area / pi) (metres; the disk radius of Eq. 4.1).
float64[] centers
float64[] normals
float64[] sizes
# True when l_c = 0: no free border (clac / constrained friction).
bool[] constrained
