"""The viewer's real window, under Xvfb (Debian's ``xvfb``), driven by
``xdotool``: it opens, keys switch the shading mode, a mouse drag orbits,
the ``P`` key writes screenshots, whose pixels show the mode's colours and
the orbit's change; Escape closes it.  Skipped where Xvfb or xdotool is
missing (``.ci/run`` installs both when it runs as root)."""

import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

pytestmark = pytest.mark.skipif(not (shutil.which("Xvfb") and shutil.which("xdotool")),
                                reason="Xvfb or xdotool missing (Debian: apt-get install xvfb xdotool)")


@pytest.fixture(scope="module")
def display():
    for n in range(91, 120):  # a free display number
        if not os.path.exists(f"/tmp/.X11-unix/X{n}") and not os.path.exists(f"/tmp/.X{n}-lock"):
            break
    server = subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    env = dict(os.environ, DISPLAY=f":{n}")
    for _ in range(50):
        if subprocess.run(["xdotool", "getdisplaygeometry"], env=env, capture_output=True).returncode == 0:
            break
        time.sleep(0.1)
    else:
        server.kill()
        pytest.skip("Xvfb did not start")
    yield env
    server.terminate()
    server.wait(timeout=10)


def xdo(env, *args):
    return subprocess.run(["xdotool", *map(str, args)], env=env, capture_output=True, text=True, timeout=30)


def shot(env, window, folder, before):
    """Press P and wait for the new screenshot; returns it as an array."""
    xdo(env, "key", "--window", window, "p")
    for _ in range(100):
        new = sorted(set(folder.glob("linegeo-view-*.png")) - before)
        if new:
            time.sleep(0.3)  # (written whole by then)
            before.add(new[0])
            return np.asarray(Image.open(new[0]).convert("RGB")).astype(int)
        time.sleep(0.1)
    raise AssertionError("no screenshot appeared")


def test_the_window_opens_switches_modes_orbits_and_takes_screenshots(display, tmp_path):
    env = display
    proc = subprocess.Popen([sys.executable, "-m", "viewer", "--size", "320x240", "--pause", "--no-light-cube"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        found = xdo(env, "search", "--sync", "--onlyvisible", "--name", "linegeo-view")
        assert found.returncode == 0, proc.stderr.read() if proc.poll() is not None else found.stderr
        window = found.stdout.split()[0]
        xdo(env, "windowfocus", "--sync", window)
        time.sleep(1.0)
        taken = set()
        xdo(env, "key", "--window", window, "1")  # diffuse
        time.sleep(0.5)
        diffuse = shot(env, window, tmp_path, taken)
        xdo(env, "key", "--window", window, "2")  # toon bands
        time.sleep(0.5)
        toon = shot(env, window, tmp_path, taken)
        background = diffuse[0, 0]
        model = (np.abs(diffuse - background).max(axis=-1) > 10)
        assert model.mean() > 0.05
        # toon: a few flat shades (bands x materials, and the hull's black); diffuse: a gradient of many
        def shades(img):
            colours, counts = np.unique(img[model].reshape(-1, 3), axis=0, return_counts=True)
            return int((counts > 0.002 * model.sum()).sum())
        assert shades(diffuse) > 2 * shades(toon)
        # a drag orbits the camera: the model turns
        x, y = 160, 120
        xdo(env, "mousemove", "--window", window, x, y)
        xdo(env, "mousedown", "1")
        for dx in range(0, 90, 10):
            xdo(env, "mousemove", "--window", window, x + dx, y)
            time.sleep(0.05)
        xdo(env, "mouseup", "1")
        time.sleep(0.5)
        turned = shot(env, window, tmp_path, taken)
        changed = (np.abs(turned - toon).max(axis=-1) > 30).mean()
        assert changed > 0.02
        assert (np.abs(turned - background).max(axis=-1) > 10).mean() > 0.05  # still in view
        xdo(env, "key", "--window", window, "Escape")
        assert proc.wait(timeout=30) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
