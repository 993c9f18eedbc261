"""The PyBullet rig: an SDH-style hand with six tactile pads grasping the thesis' objects."""
