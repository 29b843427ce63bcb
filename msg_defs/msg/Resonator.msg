# A surface piece that an event sets vibrating (Sec. 4.3.2-4.3.3).

# S_G region the resonator stands for (or the part of it up to a ridge).
uint32 region_id

# Mean ruling length l_r and total free curved border length l_c (metres);
# the sound bank is indexed by (l_r, l_c).
float64 l_r
float64 l_c

# Centre and unit normal of the resonator (world frame), used by the dipole
# spatialization (Sec. 4.3.4), and its size a: the radius of the disk of
# equal area, sqrt(area / pi) (metres; the disk radius of Eq. 4.1).
geometry_msgs/Point center
geometry_msgs/Vector3 normal
float64 size

# True when l_c = 0: no free border (clac / constrained friction).
bool constrained
