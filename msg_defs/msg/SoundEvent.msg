# One sound-producing event of a frame (Sec. 4.3.2, 4.4).
uint8 KIND_CRUMPLE = 0
uint8 KIND_FRICTION = 1
uint8 KIND_TEAR = 2
uint8 kind

# Crumple: sum of the mean-curvature changes |dH| over the event's grid nodes,
# each times its grid cell's area (metres); friction: mean sliding speed (m/s);
# tear: length torn this frame (metres). Non-negative.
float64 amplitude

# Where the event happened (world frame, metres).
geometry_msgs/Point position

# For friction events: what the sheet rubs against.
uint8 CONTACT_NONE = 0
uint8 CONTACT_TABLE = 1
uint8 CONTACT_SELF = 2
uint8 contact

# Tear events: tip speed (m/s); 0 otherwise.
float64 tear_speed

Resonator[] resonators
