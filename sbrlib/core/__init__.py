"""The base every layer stands on: argument checks, discounted returns, progress bars and the
episode record with the loops that play episodes and score policies. Imports nothing else of
sbrlib.
"""
