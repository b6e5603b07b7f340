"""Screenshot of the Rerun viewer showing a replay (docs/replay.png).

    python python/tools/replay_screenshot.py FILE.rrd OUT.png [--time S] [--size 1600x900]

Spawns a headless viewer (``rerun --headless``; needs a Vulkan adapter, e.g.
Mesa's lavapipe: ``apt-get install mesa-vulkan-drivers``), opens the
recording, puts the time cursor at ``--time`` (s of the timeline ``t``,
paused) and saves a screenshot. Not part of the package or the tests.
"""

import argparse
import os
import time

import rerun as rr

ap = argparse.ArgumentParser()
ap.add_argument("rrd")
ap.add_argument("png")
ap.add_argument("--time", type=float, default=4.0)
ap.add_argument("--size", default="1600x900")
ap.add_argument("--port", type=int, default=19876)
a = ap.parse_args()

viewer = rr.Viewer.spawn(headless=True, port=a.port, hide_welcome_screen=True, extra_args=["--window-size", a.size])
try:
    viewer.open(os.path.abspath(a.rrd))
    time.sleep(5)
    viewer.set_time("t", duration=a.time, play_state="paused")
    time.sleep(3)
    viewer.save_screenshot(os.path.abspath(a.png))
finally:
    viewer.quit()
