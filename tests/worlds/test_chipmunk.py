"""Borrowed chipmunk pointers, and simulations that survive garbage collection on other threads.

The threaded tests play robot and omni-robot episodes in a child process (an abort would take
pytest with it) while other threads collect garbage, as a Jupyter kernel's threads do. Before the
robot and the arena borrowed their pointers (:mod:`sbrlib.worlds.chipmunk` says why that matters),
20 of 20 children aborted or crashed in each test (``Aborting due to Chipmunk error: ... Failed
condition: !space->locked``, SIGSEGV or SIGBUS).
"""

import subprocess
import sys
import textwrap

import numpy as np
import pymunk
import pytest

from sbrlib.course.maintainer.execution import process_ending
from sbrlib.worlds.chipmunk import _handle, lib, pointer
from sbrlib.worlds.omni import OmniArena
from sbrlib.worlds.robot import Robot

# One child process: ``play`` runs random-command episodes, a new robot for most (both builds,
# so the harder reset too), a reused robot reset for the others, and a new ball-chase arena
# beside each (its reset rebuilds the space), so that spaces are freed all the time.
CHILD = textwrap.dedent("""
    import gc, sys, threading, time
    import numpy as np
    from sbrlib.worlds.omni import ACTIONS, OmniArena
    from sbrlib.worlds.robot import Robot

    def play(episodes, seed, collect_after_each=False):
        rng = np.random.default_rng(seed)
        reused = Robot(harder=True)
        for episode in range(episodes):
            robot = reused if episode % 3 == 2 else Robot(harder=episode % 2 == 1)
            robot.reset(rng)
            while not robot.done:
                robot.step(rng.uniform(-70.0, 70.0))
            if collect_after_each:
                gc.collect()
            arena = OmniArena(moving_ball=episode % 2 == 1)
            arena.reset(rng)
            for _ in range(10):
                if arena.step(ACTIONS[rng.integers(len(ACTIONS))])[1]:
                    break
            if collect_after_each:
                gc.collect()

    def collect(stop):
        while not stop.is_set():
            garbage = [[object()] for _ in range(100)]
            gc.collect()
            time.sleep(0.001)

    gc.freeze()  # what the imports made is never collected: collections stay quick
    how, episodes = sys.argv[1], int(sys.argv[2])
    if how == "beside collectors":
        stop = threading.Event()
        collectors = [threading.Thread(target=collect, args=(stop,)) for _ in range(2)]
        for thread in collectors:
            thread.start()
        play(episodes, seed=0)
        stop.set()
        for thread in collectors:
            thread.join()
    else:  # "two players": each thread plays its own robots and collects after each episode
        players = [threading.Thread(target=play, args=(episodes, seed, True)) for seed in (1, 2)]
        for thread in players:
            thread.start()
        for thread in players:
            thread.join()
    print("survived")
""")


def run_child(how: str, episodes: int) -> None:
    child = subprocess.run([sys.executable, "-c", CHILD, how, str(episodes)],
                           capture_output=True, text=True, timeout=120)
    assert child.returncode == 0 and child.stdout == "survived\n", (
        f"the child playing {episodes} episodes ({how}) ended with "
        f"{process_ending(child.returncode)}:\n{child.stderr}")


def test_episodes_beside_threads_that_collect_garbage():
    # 400 episodes: 10,934 robot steps and 3,996 arena steps, 667 spaces freed; before the
    # fix, 20 of 20 such children died (SIGABRT 14, SIGSEGV 5, SIGBUS 1)
    run_child("beside collectors", 400)


def test_two_threads_each_playing_its_own_robots():
    # 2 x 500 episodes: 27,117 robot steps and 9,983 arena steps; before the fix, 20 of 20 such
    # children died (SIGABRT 14, SIGSEGV 5, SIGBUS 1)
    run_child("two players", 500)


@pytest.mark.parametrize("simulation", [Robot(), Robot(harder=True), OmniArena(),
                                        OmniArena(moving_ball=True)],
                         ids=["robot", "harder robot", "fixed ball", "moving ball"])
def test_each_c_object_of_a_simulation_has_one_owner_its_pymunk_object(simulation):
    # what the robot held before the fix, a second owning handle, showed here as 2 owners
    simulation.reset(np.random.default_rng(0))
    space = simulation._space
    for obj in (space, space.static_body, *space.bodies, *space.shapes, *space.constraints):
        owners = sys.getrefcount(_handle(obj)) - 1  # (getrefcount's argument is one reference)
        assert owners == 1, obj


def test_a_pymunk_space_frees_its_c_space_before_what_is_in_it():
    # CPython frees attributes in the order they were first assigned: the C space goes first,
    # while the space's dictionaries still hold every shape, body and joint (sbrlib.worlds.chipmunk)
    order = list(vars(pymunk.Space()))
    assert all(order.index("_space") < order.index(name)
               for name in ("_shapes", "_bodies", "_static_body", "_constraints"))


@pytest.mark.parametrize("make, handle", [
    (pymunk.Space, "_space"), (lambda: pymunk.Body(1.0, 1.0), "_body"),
    (lambda: pymunk.Circle(None, 1.0), "_shape"),
    (lambda: pymunk.SimpleMotor(pymunk.Body(1.0, 1.0), pymunk.Body(1.0, 1.0), 0.0),
     "_constraint")])
def test_a_pointer_is_pymunks_c_object_and_holds_no_reference_to_it(make, handle):
    obj = make()
    owned = getattr(obj, handle)
    references = sys.getrefcount(owned)
    borrowed = pointer(obj)
    assert sys.getrefcount(owned) == references  # dropping obj frees the C object at once
    assert borrowed == owned  # the same address


def test_a_pointer_reaches_the_c_object():
    body = pymunk.Body(2.0, 3.0)
    body.angle = 0.25
    assert lib.cpBodyGetAngle(pointer(body)) == 0.25
    assert lib.cpBodyGetMass(pointer(body)) == 2.0


@pytest.mark.parametrize("obj", [None, 3, np.zeros(2), pymunk.Vec2d(0, 0)])
def test_only_pymunk_objects_have_a_pointer(obj):
    with pytest.raises(TypeError, match="only a pymunk Space, Body, Shape or Constraint"):
        pointer(obj)
