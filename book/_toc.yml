# Only chapters that exist are listed; a missing file fails the strict build.
format: jb-book
root: book/intro
chapters:
  - file: book/run
  - file: notebooks/01_discounted_rewards
  - file: notebooks/02_reward_design
  - file: notebooks/03_pid_expert
  - file: notebooks/04_imitation_learning
  - file: notebooks/05_policy_improvement
  - file: notebooks/06_q_learning
  - file: notebooks/07_deep_rl_cartpole
  - file: book/glossary
  - file: book/instructors
  - file: book/references
