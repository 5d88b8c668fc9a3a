"""Render and encode one 800-step episode of the expert as a GIF: prints seconds and bytes.

Aim: under 1 s and under 1 MB, at 25 frames per second of robot time (every second step drawn).
"""

import time

from sbrlib.drawing.gif import GIF_FPS, gif_bytes
from sbrlib.drawing.robot import FRAME_HEIGHT, FRAME_SKIP, FRAME_WIDTH
from sbrlib.envs.robot_episode import run_episode
from sbrlib.policies.pid import Pid


def main() -> None:
    start = time.perf_counter()
    episode = run_episode(Pid(), seed=0, render=True)
    simulated = time.perf_counter()
    gif = gif_bytes(episode.frames)
    done = time.perf_counter()
    print(f"episode: {episode.steps} steps, {len(episode.frames)} frames of "
          f"{FRAME_WIDTH}x{FRAME_HEIGHT} (every {FRAME_SKIP}nd step, {GIF_FPS} fps)")
    print(f"simulate + draw: {simulated - start:.3f} s, encode: {done - simulated:.3f} s, "
          f"total: {done - start:.3f} s (aim < 1 s)")
    print(f"GIF size: {len(gif):,} bytes = {len(gif) / 1e6:.2f} MB (aim < 1 MB)")


if __name__ == "__main__":
    main()
