"""The worlds, the physics layer: the self-balancing robot and the omni robot (pymunk), the grid
world and the reward-design grid. No drawing, no gymnasium; imports only :mod:`sbrlib.core`.
"""
