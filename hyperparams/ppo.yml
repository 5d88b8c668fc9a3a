# RL Zoo (rl_zoo3) hyperparameters for PPO on sbrlib's environments. Usage:
#
#   .venv/bin/python -m rl_zoo3.train --algo ppo --env sbrlib/SelfBalancingRobot-v0 \
#       --gym-packages sbrlib --conf-file hyperparams/ppo.yml
#
# The observations the learners need come from wrappers, not env_kwargs: rl_zoo3 2.9.2 builds its
# evaluation env (EvalCallback, every 25,000 steps by default) with the env_wrapper of an entry
# but without its env_kwargs. sbrlib.envs.robot.FeaturesObservation and
# sbrlib.envs.omni.RelativeObservation give, number for number, what observation="features"
# and observation="relative" give. Only the ball chase's moving_ball is a keyword argument, so
# RL Zoo's evaluations of that entry see a fixed ball unless --eval-env-kwargs moving_ball:True.
#
# benchmarks/rl_zoo.py trains every entry and scores it on held-out seeds.

# The robot, the motor command as a number. The hyperparameters of benchmarks/sb3_ppo_robot.py.
sbrlib/SelfBalancingRobot-v0:
  env_wrapper:
    - sbrlib.envs.robot.FeaturesObservation  # the tilt rate: the raw sensors hold no velocity
    # the env's actions are motor units in [-70, 70]; PPO's Gaussian policy expects [-1, 1]
    - gymnasium.wrappers.RescaleAction:
        min_action: -1.0
        max_action: 1.0
  n_envs: 8
  n_timesteps: 299008  # 73 rollouts of 8 x 512 steps
  policy: MlpPolicy
  n_steps: 512  # 8 x 512 = 4096 steps per update
  batch_size: 256
  gamma: 0.99
  learning_rate: lin_3e-4  # linear to 0
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"  # start with std 0.37 of [-1, 1]

# The robot with the course's 23 motor commands; the continuous entry's settings.
sbrlib/SelfBalancingRobotDiscrete-v0:
  env_wrapper: sbrlib.envs.robot.FeaturesObservation  # as above
  n_envs: 8
  n_timesteps: 299008
  policy: MlpPolicy
  n_steps: 512
  batch_size: 256
  gamma: 0.99
  learning_rate: lin_3e-4
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64])"

# The ball chase with the moving ball and its default sparse reward (+10 for the catch, -0.01 a
# step), unscaled: a random policy already catches most balls within the 1000 steps, so the catch
# is not rare. The "relative" observation (the ball in the robot's own frame) makes the best action
# a function of few numbers: PPO catches in 17 steps on average, against 73 with the default
# "absolute" observation (which also catches 50/50) and 40/50 with "position" (no ball seen)
# (one training seed each, benchmarks/rl_zoo.py).
sbrlib/BallChase-v0:
  env_kwargs:
    moving_ball: true
  env_wrapper: sbrlib.envs.omni.RelativeObservation
  n_envs: 8
  n_timesteps: 200000  # catches about all by 60k; the rest shortens the chase
  policy: MlpPolicy
  n_steps: 256  # 8 x 256 = 2048 steps per update
  batch_size: 256
  gamma: 0.99
  learning_rate: lin_3e-4
  ent_coef: 0.01  # a small entropy bonus: the 27 actions stay tried early on
  policy_kwargs: "dict(net_arch=[64, 64])"
