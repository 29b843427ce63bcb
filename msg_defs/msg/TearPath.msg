# One tear in the sheet (Chapter 3).
#
# Coarse path: the tear's points s_0 .. s_t as propagated; detailed path: the
# fibre-texture walk between them (Sec. 3.2.2). Points are flattened:
# pattern arrays are [u0, v0, u1, v1, ...] (metres), 3D arrays are
# [x0, y0, z0, x1, ...] (metres, world frame).
uint32 id
float64[] pattern_points
float64[] points
float64[] detail_pattern_points
float64[] detail_points

# True while the tip can still advance; false once it reached the boundary.
bool active
