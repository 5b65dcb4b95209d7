"""Demonstrations: recording, bags and skeleton mapping.

The library modules (everything outside ``lff_teach.nodes``) never import rclpy.
"""
