"""Policies: the PID expert, the networks, the network and table policies and the discretisers
that feed a table. Imports the envs layer and below.
"""
