"""paper_ros: virtual paper that bends, crumples, tears and sounds, over ROS 2.

Layers, each importing only the ones below it (docs/architecture.md; the
contracts in .importlinter are checked by the tests):
  runtime/   import-time set-up: numerics pinning, numba cache, paths, params
  geometry/  2D/3D helpers shared by sheet and sound
  linalg/    sparse LDLᵀ factorizations
  sheet/     ROS-free simulation core (Ch. 2 crumpling, Ch. 3 tearing)
  sound/     ROS-free sound core (Ch. 4)
  io/        file formats: scenarios, MCAP bags, WAV, sound banks, checkpoints
  run/       ROS-free drivers: scenario timelines, core runs, the frame value
  ros/       everything that imports rclpy or paper_msgs: nodes, harness, CLI
"""
from paper_ros.runtime import jit_cache as _jit_cache
from paper_ros.runtime import numerics as _numerics

_numerics.pin()          # before numpy, scipy or numba load (runtime/numerics.py: the same sums on every CPU)
_jit_cache.use()         # before numba loads: a numba cache per source version (runtime/jit_cache.py)

__version__ = "0.1.0"
