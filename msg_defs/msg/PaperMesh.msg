# The simulated sheet at one frame (topic /paper/mesh): everything a viewer, a
# test or the audio side needs. Arrays are flattened row-major: N vertices,
# T triangles.
std_msgs/Header header

# Simulation frame index (0 for the first published frame).
uint64 frame

# The sheet as drawn: 3D positions [x, y, z]*N (metres, world frame) and the
# matching pattern positions [u, v]*N (metres, flat sheet). These are the
# physical mesh S_P's vertices; once a tear is there, its lips lie on the
# tear's detailed path (Sec. 3.3.4): S_P's lip vertices moved onto it and the
# path's points after S_P's vertices, the band of triangles along each lip
# triangulated again. Vertex indices below are S_P's.
float64[] vertices
float64[] pattern_vertices

# Triangles [i, j, k]*T, counter-clockwise in the pattern.
uint32[] triangles

# Per triangle: the S_G region it belongs to and that region's kind.
uint8 KIND_FLAT = 0
uint8 KIND_CURVED = 1
uint32[] region_ids
uint8[] region_kinds

# Per triangle: the connected piece it belongs to (pieces appear when a tear
# reaches the boundary).
uint32[] piece_ids

# Interior singular vertices (cone apices, Sec. 2.4.3) and boundary junction
# vertices (Sec. 2.5.1), as indices into vertices.
uint32[] singular_vertices
uint32[] junction_vertices

# Rulings of the curved regions as vertex index pairs [a, b]*R.
uint32[] rulings

# Boundary loops: loop k is boundary_vertices[boundary_offsets[k] :
# boundary_offsets[k+1]] (offsets has one entry per loop plus the end).
uint32[] boundary_offsets
uint32[] boundary_vertices

# Tears, coarse and detailed, in pattern and 3D.
TearPath[] tears

# Vertices touching the table and the sheet itself this frame.
uint32[] table_contacts
uint32[] self_contacts

# Isometry measures of Table 2.4: mean edge compression (fraction) and the
# fraction of edges compressed by more than 1 %.
float64 c_mean
float64 n_comp
