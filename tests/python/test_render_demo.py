"""The README's main command, tools/render_demo.py (tools/cadenza render), on the first seconds of the
bundled piece at a small size: a video with sound whose frames show the pianist moving, framed by
the camera, and a baked animation that loads in Godot."""

import json
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO

GODOT = os.environ.get("GODOT", "godot")
SECONDS = 4.0
WIDTH, HEIGHT = 480, 270
SAMPLES_PER_SECOND = 5


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    out = tmp_path_factory.mktemp("render")
    # In its own process group, killed whole on a timeout: a demo that never quits (a script error
    # keeps the movie writer going) must not leave Godot rendering after the test.
    render = subprocess.Popen(
        [sys.executable, str(REPO / "tools" / "render_demo.py"), "--out", str(out), "--seconds", str(SECONDS),
         "--size", f"{WIDTH}x{HEIGHT}"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )
    try:
        stdout, stderr = render.communicate(timeout=900)
    except subprocess.TimeoutExpired:
        os.killpg(render.pid, signal.SIGKILL)
        stdout, stderr = render.communicate()
        pytest.fail(f"the render did not finish in 900 s:\n{stdout}{stderr}")
    assert render.returncode == 0, stdout + stderr
    return out, stdout


def probe(path):
    done = subprocess.run(["ffprobe", "-v", "error", "-show_streams", "-show_format", "-of", "json", str(path)],
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def frames(path, per_second):
    """The video's frames, `per_second` of them a second, as an array [frame, y, x, rgb]."""
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(path), "-vf", f"fps={per_second}", "-f", "rawvideo",
                          "-pix_fmt", "rgb24", "-"], capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(-1, HEIGHT, WIDTH, 3).astype(np.float32)


def test_it_says_where_everything_is(rendered):
    out, stdout = rendered
    for name in ["performance.mp4", "performance.res", "framing.json", "still-1.png", "still-2.png", "still-3.png"]:
        assert (out / name).stat().st_size > 0
        assert str(out / name) in stdout
    assert not [p for p in out.iterdir() if p.name.startswith(".partial")], "no half-made files left"


def test_the_video_has_picture_and_sound_for_the_whole_performance(rendered):
    out, _ = rendered
    info = probe(out / "performance.mp4")
    kinds = {s["codec_type"]: s for s in info["streams"]}
    assert kinds["video"]["codec_name"] == "h264"
    assert (kinds["video"]["width"], kinds["video"]["height"]) == (WIDTH, HEIGHT)
    assert kinds["audio"]["codec_name"] == "aac"
    assert abs(float(info["format"]["duration"]) - SECONDS) < 0.5
    sound = subprocess.run(["ffmpeg", "-v", "error", "-i", str(out / "performance.mp4"), "-f", "s16le", "-ac", "1",
                            "-"], capture_output=True, check=True).stdout
    samples = np.frombuffer(sound, np.int16).astype(np.float64) / 32768.0
    assert np.sqrt(np.mean(samples ** 2)) > 0.005, "the piano is heard"


def test_the_pianist_is_in_frame_and_moves(rendered):
    out, _ = rendered
    framing = json.loads((out / "framing.json").read_text())
    joints = np.array(framing["frames"], np.float64)  # [frame, joint, xy]
    assert framing["size"] == [WIDTH, HEIGHT]
    assert joints.shape[1] == 14
    assert (joints[..., 0] > 0).all() and (joints[..., 0] < WIDTH).all(), "every joint in frame, every frame"
    assert (joints[..., 1] > 0).all() and (joints[..., 1] < HEIGHT).all()
    # Where the pianist is on screen: the joints' box, with a margin for the body around them.
    left, top = np.maximum(joints.min(axis=(0, 1)) - 20, 0).astype(int)
    right, bottom = np.minimum(joints.max(axis=(0, 1)) + 20, [WIDTH, HEIGHT]).astype(int)
    video = frames(out / "performance.mp4", SAMPLES_PER_SECOND)
    assert len(video) >= SECONDS * SAMPLES_PER_SECOND - 1
    change = np.abs(np.diff(video, axis=0)).mean(axis=3)  # [pair, y, x]
    inside = np.zeros((HEIGHT, WIDTH), bool)
    inside[top:bottom, left:right] = True
    moving = change[:, inside].mean(axis=1)
    assert (moving > 0.2).mean() >= 0.8, f"consecutive frames differ where the pianist is: {moving.round(2)}"
    assert change[:, inside].mean() > 4 * change[:, ~inside].mean(), "what moves is the pianist, not the stage"


def test_the_stills_show_different_poses(rendered):
    out, _ = rendered
    stills = []
    for n in (1, 2, 3):
        raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(out / f"still-{n}.png"), "-f", "rawvideo",
                              "-pix_fmt", "rgb24", "-"], capture_output=True, check=True).stdout
        stills.append(np.frombuffer(raw, np.uint8).astype(np.float32))
    for a, b in [(0, 1), (1, 2)]:
        assert np.abs(stills[a] - stills[b]).mean() > 0.2, f"still {a + 1} and {b + 1} differ"


def test_the_baked_animation_loads_in_godot(rendered, tmp_path):
    out, _ = rendered
    check = tmp_path / "check.gd"
    check.write_text(
        "extends SceneTree\n"
        "func _init():\n"
        f"\tvar animation: Animation = load(\"{out / 'performance.res'}\")\n"
        "\tprint(\"@@ %d %f\" % [animation.get_track_count(), animation.length])\n"
        "\tquit()\n"
    )
    run = subprocess.run([GODOT, "--headless", "--path", str(REPO / "godot_project"), "-s", str(check)],
                         capture_output=True, text=True, timeout=120)
    line = next(line for line in run.stdout.splitlines() if line.startswith("@@ "))
    tracks, length = line.split()[1:]
    assert int(tracks) == 15, "a rotation track per canonical joint and the hips' position"
    assert float(length) > 100.0, "the whole piece is baked, not only the rendered seconds"
