"""ROS-free sound core: events, resonators, bank, synthesis, spatialization.

Nothing in this package imports rclpy.
"""
