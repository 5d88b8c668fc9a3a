"""The learners, one module per algorithm: imitation, REINFORCE, Q-learning, DQN and the
steps-to-catch regression. Every RL learner has one shape, ``train(make_env, config) ->
(policy, log)``. Imports the policies layer and below.
"""
