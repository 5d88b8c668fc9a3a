"""Every picture: frames of the robot, the omni arena, CartPole-v1 and the grid world, and their
GIFs. Draws the worlds' state; imports :mod:`sbrlib.worlds` and :mod:`sbrlib.core` only.
"""
