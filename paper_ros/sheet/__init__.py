"""ROS-free sheet core: pattern, meshes, physics, crumpling, tearing.

Nothing in this package imports rclpy.
"""
