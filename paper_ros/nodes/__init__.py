"""Thin rclpy nodes: they translate messages, call the core and publish."""
