# RL Zoo (rl_zoo3) hyperparameters for DQN on sbrlib's environments with discrete actions. Usage:
#
#   .venv/bin/python -m rl_zoo3.train --algo dqn --env sbrlib/SelfBalancingRobotDiscrete-v0 \
#       --gym-packages sbrlib --conf-file hyperparams/dqn.yml
#
# The observations the learners need come from wrappers, not env_kwargs: rl_zoo3 2.9.2 builds its
# evaluation env (EvalCallback, every 25,000 steps by default) with the env_wrapper of an entry
# but without its env_kwargs. sbrlib.envs.robot.FeaturesObservation and
# sbrlib.envs.omni.RelativeObservation give, number for number, what observation="features"
# and observation="relative" give. Only the ball chase's moving_ball is a keyword argument, so
# RL Zoo's evaluations of that entry see a fixed ball unless --eval-env-kwargs moving_ball:True.
#
# benchmarks/rl_zoo.py trains every entry and scores it on held-out seeds.

# The robot with the course's 23 motor commands: the course's own DQN recipe "robot-dqn"
# (sbrlib.course.maintainer.registry, sbrlib.learners.dqn.Config), itself RL Zoo's CartPole-v1 settings with
# a longer budget and a shorter exploration for 800-step episodes and 23 actions, without its
# early stop (RL Zoo trains all n_timesteps).
sbrlib/SelfBalancingRobotDiscrete-v0:
  env_wrapper: sbrlib.envs.robot.FeaturesObservation  # the raw sensors hold no velocity
  n_timesteps: 150000
  policy: MlpPolicy
  # the recipe's step, but decaying linearly to 0 and a buffer holding the whole run: the
  # course's DQN keeps its best validated network and stops at a perfect validation; RL Zoo keeps
  # the last network, and with a constant step and a 100k buffer (the early falls evicted) one of
  # two training seeds collapsed after 125k steps (balanced 0/50 held-out)
  learning_rate: lin_2.3e-3
  buffer_size: 150000
  learning_starts: 2000
  batch_size: 64
  gamma: 0.99
  target_update_interval: 256
  train_freq: 256  # every 256 steps ...
  gradient_steps: 128  # ... 128 gradient steps
  exploration_fraction: 0.1
  exploration_final_eps: 0.04
  policy_kwargs: "dict(net_arch=[64, 64])"

# The ball chase with the moving ball and its default sparse reward, unscaled; the "relative"
# observation (the ball in the robot's own frame; see hyperparams/ppo.yml). The robot entry's
# settings with a constant, smaller step.
sbrlib/BallChase-v0:
  env_kwargs:
    moving_ball: true
  env_wrapper: sbrlib.envs.omni.RelativeObservation
  n_timesteps: 200000
  policy: MlpPolicy
  learning_rate: 1.0e-3  # (1e-3 without the dot is a string in YAML 1.1)
  buffer_size: 100000
  learning_starts: 2000
  batch_size: 64
  gamma: 0.99
  target_update_interval: 256
  train_freq: 256
  gradient_steps: 128
  exploration_fraction: 0.1
  exploration_final_eps: 0.04
  policy_kwargs: "dict(net_arch=[64, 64])"
