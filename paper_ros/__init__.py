"""paper_ros: virtual paper that bends, crumples, tears and sounds, over ROS 2.

Layers (see README and ../shared/design.md):
  sheet/  ROS-free simulation core
  sound/  ROS-free sound core
  io/     file formats: scenarios, MCAP bags, rerun, WAV, sound banks
  nodes/  thin rclpy nodes that convert messages and call the core
"""
from paper_ros import jit_cache as _jit_cache
from paper_ros import numerics as _numerics

_numerics.pin()          # before numpy, scipy or numba load (numerics.py: the same sums on every CPU)
_jit_cache.use()         # before numba loads: a numba cache per source version (jit_cache.py)

__version__ = "0.1.0"
