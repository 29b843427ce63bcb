# One finger handle holding the sheet.
#
# A handle is identified by a stable id for its whole life: it may appear,
# move, release (grip = false) and re-grip under the same id.

# Stable handle id, e.g. "left_index". Non-empty, unique within a message.
string id

# The point of the sheet the handle holds, in pattern (2D, flat sheet)
# coordinates, metres. Only read when the handle (re-)grips.
float64 pattern_u
float64 pattern_v

# Target pose of the finger in the world frame (header.frame_id of the
# enclosing Handles message): position in metres; the orientation's local z
# axis is the normal of the finger's tangent plane (Sec. 2.3.1 of the thesis).
geometry_msgs/Pose target

# True while the finger holds the sheet; false releases it.
bool grip
