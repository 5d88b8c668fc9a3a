"""The shared episode record (lengths, totals, discounted returns, success), the recorded episode
of any gymnasium env, episodes played side by side, and the one evaluate."""

import gymnasium
import numpy as np
import pytest

import sbrlib  # noqa: F401  (registers the envs)
from sbrlib.core.episode import Episode, evaluate, run_env_episode, run_episodes, success
from sbrlib.envs.robot_episode import run_episode
from sbrlib.registration import DISCRETE_ROBOT_ID as DISCRETE_ENV_ID


def test_an_episode_of_three_steps():
    episode = Episode(observations=np.zeros((4, 2)), actions=np.array([0, 1, 0]),
                      rewards=np.array([1.0, 1.0, 0.0]), terminated=True)
    assert episode.steps == len(episode) == 3 and episode.total_reward == 2.0
    # gamma 0.5: G = (1 + 0.5 * 1, 1, 0) = (1.5, 1, 0)
    np.testing.assert_allclose(episode.returns(0.5), [1.5, 1.0, 0.0])
    assert episode.frames == []
    with pytest.raises(TypeError):
        Episode(np.zeros((1, 2)), np.zeros(0), np.zeros(0), False)  # fields by keyword only


def test_run_env_episode_records_a_ball_chase_catch():
    env = gymnasium.make("sbrlib/BallChase-v0", render_mode="rgb_array")
    forward = 11  # 0.5 m ahead is caught on the third step (see test_omni)
    env_reset = env.reset

    def reset(seed=None, options=None):
        return env_reset(seed=seed, options={"robot_pose": (0.0, 0.0, 0.0),
                                             "ball_position": (0.5, 0.0)})

    class Forward:
        resets = 0

        def reset(self):
            self.resets += 1

        def __call__(self, observation):
            return forward

    env.reset = reset
    policy = Forward()
    episode = run_env_episode(policy, env, seed=0, render=True)
    assert type(episode) is Episode and policy.resets == 1
    assert episode.steps == 3 and episode.terminated
    assert episode.total_reward == pytest.approx(10 - 0.02)
    assert episode.observations.shape == (4, 7) and len(episode.frames) == 4
    with pytest.raises(ValueError, match="render_mode"):
        run_env_episode(policy, gymnasium.make("sbrlib/BallChase-v0"), 0, render=True)
    with pytest.raises(ValueError, match="render must be True or False"):
        run_env_episode(policy, env, 0, render="yes")


def test_run_env_episode_records_a_gymnasium_episode():
    class Counting:  # pushes right; counts its resets
        resets = 0

        def reset(self):
            self.resets += 1

        def __call__(self, observation):
            return 1

    policy, env = Counting(), gymnasium.make("CartPole-v1")
    episode = run_env_episode(policy, env, seed=3)
    assert policy.resets == 1 and episode.terminated and episode.frames == []
    assert episode.observations.shape == (episode.steps + 1, 4)
    assert episode.actions.tolist() == [1] * episode.steps
    assert episode.rewards.tolist() == [1.0] * episode.steps  # CartPole pays the last step too
    np.testing.assert_array_equal(episode.observations[0], env.reset(seed=3)[0])
    assert run_env_episode(policy, env, seed=3) == episode
    for kwargs, message in (({"seed": -1}, "seed must be an integer >= 0"),
                            ({"seed": 0, "render": True}, "render_mode='rgb_array'"),
                            ({"seed": 0, "render": "yes"}, "render must be True or False")):
        with pytest.raises(ValueError, match=message):
            run_env_episode(policy, env, **kwargs)


def test_run_env_episode_on_the_robot_env_is_run_episode():
    env = gymnasium.make(DISCRETE_ENV_ID, render_mode="rgb_array")
    episode = run_env_episode(lambda observation: 11, env, seed=4, render=True)  # motor off
    robot = run_episode(lambda observation: 0.0, seed=4)
    assert episode.steps == robot.steps and episode.terminated == robot.terminated
    np.testing.assert_array_equal(episode.rewards, robot.rewards)
    np.testing.assert_array_equal(episode.observations, robot.observations)
    assert len(episode.frames) == episode.steps + 1 and episode.frames[0].shape == (200, 400, 3)


def test_success_is_the_envs_word_else_a_run_to_the_step_limit():
    assert success(False, True, {"is_success": False}) is False  # the env's word wins
    assert success(True, False, {"is_success": True}) is True
    assert success(False, True, {}) is True  # CartPole-v1: 500 steps up
    assert success(True, False, {}) is False  # the pole fell
    assert success(True, True, {}) is False


class Pushes:
    """CartPole-v1: push right if the pole leans right, else left (balances some episodes)."""

    resets = 0

    def reset(self):
        self.resets += 1

    def __call__(self, observation):
        return int(observation[2] + 0.5 * observation[3] > 0)


def test_evaluate_agrees_with_episodes_played_one_by_one():
    policy, env, seeds = Pushes(), gymnasium.make("CartPole-v1"), range(20, 30)
    one_by_one = [run_env_episode(policy, env, seed) for seed in seeds]
    scores = evaluate(policy, "CartPole-v1", seeds)
    assert policy.resets == 20  # reset before every episode, both ways
    assert scores.seeds.tolist() == list(seeds) and scores.episodes == 10
    assert scores.lengths.tolist() == [e.steps for e in one_by_one]
    assert scores.total_rewards.tolist() == [e.total_reward for e in one_by_one]
    assert scores.successes.tolist() == [e.steps == 500 for e in one_by_one]
    assert scores.success_count == sum(e.success for e in one_by_one)
    assert scores.success_rate == scores.success_count / 10
    assert scores.mean_total_reward == pytest.approx(np.mean([e.steps for e in one_by_one]))


def test_evaluate_counts_the_robots_balanced_episodes_and_the_caught_balls():
    from sbrlib.policies.pid import Pid

    robot = evaluate(Pid(), "sbrlib/SelfBalancingRobot-v0", range(3))
    assert robot.success_count == 3 and robot.lengths.tolist() == [800] * 3
    assert robot.total_rewards.tolist() == [800.0] * 3  # 1 for each step up
    still = evaluate(lambda observation: 0.0, "sbrlib/SelfBalancingRobot-v0", range(3))
    assert still.success_count == 0 and still.first_seed() is None
    assert still.first_seed(success=False) == 0
    # the ball chase's env kwargs pass through; standing still catches no ball in 20 steps
    chase = evaluate(lambda observation: 13, "sbrlib/BallChase-v0", [5], moving_ball=True,
                     max_episode_steps=20)
    assert chase.success_count == 0 and chase.lengths.tolist() == [20]
    assert chase.total_rewards[0] == pytest.approx(-0.2)


@pytest.mark.parametrize("seeds, message", [([], "at least one seed"),
                                            ([1, -1], "seed must be an integer >= 0"),
                                            ([1.5], "seed must be an integer >= 0")])
def test_evaluate_refuses_bad_seeds(seeds, message):
    with pytest.raises(ValueError, match=message):
        evaluate(Pushes(), "CartPole-v1", seeds)


def test_episodes_side_by_side_are_the_episodes_played_one_by_one():
    policy, seeds = Pushes(), [3, 4, 5, 6]
    envs = [gymnasium.make("CartPole-v1") for _ in seeds]
    calls = []

    def act(observations, episodes):
        assert len(episodes) == len(observations)
        calls.append(episodes.tolist())
        return [policy(o) for o in observations]

    together = run_episodes(act, envs, seeds)
    alone = [run_env_episode(policy, envs[0], seed) for seed in seeds]
    assert together == alone  # every observation, action, reward and ending
    longest = max(e.steps for e in alone)
    # one call a step, for those still running, which it is told
    assert len(calls) == longest and calls[0] == [0, 1, 2, 3]
    assert calls == [[i for i, e in enumerate(alone) if e.steps > t] for t in range(longest)]
    with pytest.raises(ValueError, match="at least one env and one seed"):
        run_episodes(act, envs, [])
    with pytest.raises(ValueError, match="returned 1 actions for 4"):
        run_episodes(lambda observations, episodes: [0], envs, seeds)


def test_a_batch_policy_is_scored_side_by_side_with_the_same_episodes(monkeypatch):
    from sbrlib.core import episode
    from sbrlib.policies.network_policies import GreedyPolicy
    from sbrlib.policies.networks import QNet

    monkeypatch.setattr(episode, "SIDE_BY_SIDE", 4)  # 10 seeds on 4 envs, taking turns
    greedy = GreedyPolicy(QNet(4, 2, hidden_size=8, hidden_layers=1, seed=5))
    calls = []
    batch = greedy.batch
    greedy.batch = lambda observations, episodes: (calls.append(len(observations))
                                                   or batch(observations, episodes))
    together = evaluate(greedy, "CartPole-v1", range(40, 50))
    one_by_one = evaluate(lambda observation: greedy(observation), "CartPole-v1",
                          range(40, 50))
    assert calls and max(calls) == 4  # it did play side by side, four at a time
    for field_ in ("seeds", "total_rewards", "lengths", "successes"):
        np.testing.assert_array_equal(getattr(together, field_), getattr(one_by_one, field_))


@pytest.mark.parametrize("name, harder", [("imitation", False), ("imitation", True),
                                          ("improved", True)])
def test_a_network_policy_with_memory_scores_the_same_side_by_side(name, harder):
    """The shipped networks read features with a memory of each episode; played side by side
    (one forward pass a step for 50 episodes) they play the episodes they play one by one, on
    held-out seeds."""
    from sbrlib.course.maintainer.registry import ROBOT, ROBOT_HELD_OUT
    from sbrlib.course.student.models import load_policy

    class OneByOne:  # the policy without its batch method
        def __init__(self, policy):
            self.policy, self.reset = policy, policy.reset

        def __call__(self, observation):
            return self.policy(observation)

    policy, seeds = load_policy(name), ROBOT_HELD_OUT[3][:30]
    together = evaluate(policy, ROBOT, seeds, harder=harder)
    one_by_one = evaluate(OneByOne(policy), ROBOT, seeds, harder=harder)
    np.testing.assert_array_equal(together.lengths, one_by_one.lengths)
    np.testing.assert_array_equal(together.successes, one_by_one.successes)


def test_more_seeds_than_envs_play_each_seed_as_alone_in_seed_order():
    policy, seeds = Pushes(), [7, 8, 9, 10, 11]
    envs = [gymnasium.make("CartPole-v1") for _ in range(2)]
    calls = []

    def act(observations, episodes):
        calls.append(episodes.tolist())
        return [policy(o) for o in observations]

    together = run_episodes(act, envs, seeds)
    alone = [run_env_episode(policy, envs[0], seed) for seed in seeds]
    assert together == alone
    assert calls[0] == [0, 1] and max(len(c) for c in calls) == 2  # two envs, taking turns
    assert all(c == sorted(c) for c in calls)  # rows in episode order
    assert sorted({i for c in calls for i in c}) == [0, 1, 2, 3, 4]
    # each episode is in the calls for exactly its steps
    assert [sum(i in c for c in calls) for i in range(5)] == [e.steps for e in alone]


def test_a_sampling_network_policy_is_scored_one_episode_after_another():
    """Side by side its draws would come in another order: it plays the episodes alone."""
    import torch

    from sbrlib.course.maintainer.registry import MODELS, ROBOT
    from sbrlib.policies.network_policies import NetworkPolicy
    from sbrlib.policies.networks import Net

    net = Net.from_checkpoint(MODELS / "imitation.pt")
    seeds = range(3)
    scored = evaluate(NetworkPolicy(net, greedy=False, generator=torch.Generator().manual_seed(4)),
                      ROBOT, seeds)
    alone = NetworkPolicy(net, greedy=False, generator=torch.Generator().manual_seed(4))
    env = gymnasium.make(ROBOT)
    lengths = [run_env_episode(alone, env, seed).steps for seed in seeds]
    np.testing.assert_array_equal(scored.lengths, lengths)
