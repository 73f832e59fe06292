"""The walk filmed by MuJoCo's offscreen renderer (set ``MUJOCO_GL=egl`` or ``osmesa`` on a
machine without a display), encoded to MP4 by ``ffmpeg`` at 30 frames per second."""

from __future__ import annotations

import shutil
import subprocess

import mujoco
import numpy as np

WIDTH, HEIGHT, FPS = 640, 480, 30


def camera(robot) -> mujoco.MjvCamera:
    """A camera beside the walk, following the root link."""
    cam = mujoco.MjvCamera()
    cam.lookat[:] = robot.data.qpos[:3] - np.array([0.0, 0.0, 0.2])
    cam.distance = 1.8
    cam.azimuth = 120
    cam.elevation = -15
    return cam


def still(robot, path: str) -> None:
    """The robot's current state as a PNG."""
    import matplotlib.pyplot as plt

    with mujoco.Renderer(robot.mj, HEIGHT, WIDTH) as renderer:
        renderer.update_scene(robot.data, camera(robot))
        plt.imsave(path, renderer.render())


class Video:
    def __init__(self, robot, path: str):
        from .__main__ import BadInput

        ffmpeg = shutil.which("ffmpeg")
        if ffmpeg is None:
            raise BadInput("--video: needs `ffmpeg` on the PATH to encode the MP4")
        self.robot = robot
        self.renderer = mujoco.Renderer(robot.mj, HEIGHT, WIDTH)
        self.next = None
        self.process = subprocess.Popen(
            [ffmpeg, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
             "-s", f"{WIDTH}x{HEIGHT}", "-r", str(FPS), "-i", "-", "-pix_fmt", "yuv420p", path],
            stdin=subprocess.PIPE,
        )

    def frame(self, t: float) -> None:
        if self.next is not None and t < self.next - 1e-9:
            return
        self.next = t + 1.0 / FPS if self.next is None else self.next + 1.0 / FPS
        self.renderer.update_scene(self.robot.data, camera(self.robot))
        self.process.stdin.write(self.renderer.render().tobytes())

    def close(self) -> None:
        self.process.stdin.close()
        self.process.wait()
        self.renderer.close()
