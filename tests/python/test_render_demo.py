"""The README's main command, tools/render_demo.py (tools/cadenza render), on the first seconds of the
bundled piece at a small size: a video with sound whose frames show both performers, the pianist and
the singer, in frame, lit, facing the audience and moving, and a baked animation that loads in
Godot; rendered again, the same video."""

import json
import os
import subprocess

import numpy as np
import pytest

from conftest import REPO, render_demo

GODOT = os.environ.get("GODOT", "godot")
SECONDS = 4.0
WIDTH, HEIGHT = 480, 270
SAMPLES_PER_SECOND = 5
FPS = 30  # the render's frame rate: framing.json has an entry per frame of the video
PERFORMERS = ("pianist", "singer")
MARGIN = 20  # pixels around a performer's joints that their body covers
# What "reads" means for a region of the frame, in luma (0-255): not mostly black, not blown out.
BLACK, BLOWN_OUT = 16, 245
BRIGHTNESS = (35, 200)  # the region's mean
MOST_BLACK, MOST_BLOWN_OUT = 0.3, 0.15  # fractions of its pixels
# A face towards the camera: the cosine between the way the head faces and the way to the camera
# (1 full face, 0 profile, below 0 the back of the head).
FACING = 0.35


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    out = tmp_path_factory.mktemp("render")
    return out, render_demo(out, SECONDS, (WIDTH, HEIGHT))


def probe(path):
    done = subprocess.run(["ffprobe", "-v", "error", "-show_streams", "-show_format", "-of", "json", str(path)],
                          capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def frames(path, per_second=None):
    """The video's frames, `per_second` of them a second (all without), as an array [frame, y, x, rgb]."""
    rate = ["-vf", f"fps={per_second}"] if per_second else []
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(path), *rate, "-f", "rawvideo", "-pix_fmt", "rgb24",
                          "-"], capture_output=True, check=True).stdout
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
    samples = sound(out / "performance.mp4")
    assert np.sqrt(np.mean(samples ** 2)) > 0.005, "the piano is heard"


def sound(path):
    """The video's sound, mono samples in [-1, 1]."""
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(path), "-f", "s16le", "-ac", "1", "-"],
                         capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.int16).astype(np.float64) / 32768.0


def test_a_render_made_again_is_the_same_video(rendered, tmp_path):
    """Everything in the render runs on the frame clock and the mixed sound, so it can be made again
    for a comparison: the same frames, sound and framing. A heard position that took in the wall
    clock's time since the last mix would put two renders' stills 30-31 dB PSNR apart, and model
    predictions late from their thread on a busy machine 1.6 of 255. The frames' own change from
    one to the next (the camera drifts, the performers move) is what a frame off would show."""
    out, _ = rendered
    render_demo(tmp_path, SECONDS, (WIDTH, HEIGHT))
    first, again = frames(out / "performance.mp4"), frames(tmp_path / "performance.mp4")
    assert first.shape == again.shape
    apart = np.abs(first - again).mean(axis=(1, 2, 3))
    step = np.abs(np.diff(first, axis=0)).mean(axis=(1, 2, 3))
    print(f"two renders: {apart.max():.4f} of 255 apart at worst; one frame to the next: median {np.median(step):.3f}")
    tolerance = 0.02  # a frame's mean difference, of 255: the same frames, as x264 codes them
    assert np.median(step) > 5 * tolerance, "the check sees a frame's worth of motion"
    assert apart.max() <= tolerance, f"frame {apart.argmax()} differs by {apart.max():.3f}"
    assert np.abs(sound(out / "performance.mp4") - sound(tmp_path / "performance.mp4")).max() < 1e-3
    first_framing, framing_again = (json.loads((d / "framing.json").read_text())["performers"] for d in (out, tmp_path))
    for name in PERFORMERS:
        worst = np.abs(np.asarray(first_framing[name]["frames"]) - np.asarray(framing_again[name]["frames"])).max()
        assert worst <= 0.5, f"{name}'s joints {worst} px apart"


def sampled(per_frame, count):
    """framing.json's per-frame entries at the `count` video frames sampled SAMPLES_PER_SECOND a second."""
    return [per_frame[min(round(i * FPS / SAMPLES_PER_SECOND), len(per_frame) - 1)] for i in range(count)]


def screen_box(points, margin=0):
    """(left, top, right, bottom) in pixels, clipped to the frame: the box around `points`, `margin` wider."""
    points = np.asarray(points, np.float64).reshape(-1, 2)
    left, top = np.maximum(points.min(axis=0) - margin, 0).astype(int)
    right, bottom = np.minimum(points.max(axis=0) + margin, [WIDTH, HEIGHT]).astype(int)
    return left, top, right, bottom


def luma(video):
    return video @ np.array([0.2126, 0.7152, 0.0722], np.float32)


def region_figures(video, boxes):
    """The luma of the region `boxes` covers in each sampled frame: its mean, 5th and 95th percentiles,
    and its fractions of black and of blown-out pixels."""
    pixels = np.concatenate([luma(frame[top:bottom, left:right]).ravel()
                             for frame, (left, top, right, bottom) in zip(video, boxes)])
    return {"mean": pixels.mean(), "p5": np.percentile(pixels, 5), "p95": np.percentile(pixels, 95),
            "black": (pixels < BLACK).mean(), "blown_out": (pixels > BLOWN_OUT).mean()}


@pytest.fixture(scope="module")
def framing(rendered):
    out, _ = rendered
    return json.loads((out / "framing.json").read_text())


@pytest.fixture(scope="module")
def video(rendered):
    out, _ = rendered
    sampled_video = frames(out / "performance.mp4", SAMPLES_PER_SECOND)
    assert len(sampled_video) >= SECONDS * SAMPLES_PER_SECOND - 1
    return sampled_video


def test_both_performers_are_in_frame_every_frame(framing):
    assert framing["size"] == [WIDTH, HEIGHT]
    assert sorted(framing["performers"]) == sorted(PERFORMERS)
    assert framing["frames"] == framing["performers"]["pianist"]["frames"], "frames: the pianist's"
    for name in PERFORMERS:
        joints = np.array(framing["performers"][name]["frames"], np.float64)  # [frame, joint, xy]
        assert joints.shape[0] >= SECONDS * FPS and joints.shape[1] == 14, name
        assert (joints[..., 0] > 0).all() and (joints[..., 0] < WIDTH).all(), f"{name}: every joint, every frame"
        assert (joints[..., 1] > 0).all() and (joints[..., 1] < HEIGHT).all(), name


def test_the_performers_face_the_camera(framing):
    for name in PERFORMERS:
        facing = np.array(framing["performers"][name]["facing"])
        shown = f"cosine {facing.min():.2f} to {facing.max():.2f}"
        assert facing.min() > FACING, f"{name}'s face towards the camera: {shown}"
        nose = np.array(framing["performers"][name]["nose"])
        assert ((nose > 0) & (nose < [WIDTH, HEIGHT])).all(), f"{name}'s face in frame"


def test_the_pianist_and_the_piano_are_lit_neither_black_nor_blown_out(framing, video):
    pianist = sampled(framing["performers"]["pianist"]["frames"], len(video))
    regions = {
        "pianist": [screen_box(joints, MARGIN) for joints in pianist],
        "piano": [screen_box(box) for box in sampled(framing["regions"]["piano"], len(video))],
    }
    for name, boxes in regions.items():
        figures = region_figures(video, boxes)
        shown = ", ".join(f"{key} {value:.2f}" for key, value in figures.items())
        assert BRIGHTNESS[0] < figures["mean"] < BRIGHTNESS[1], f"{name}: {shown}"
        assert figures["black"] < MOST_BLACK, f"{name}: {shown}"
        assert figures["blown_out"] < MOST_BLOWN_OUT, f"{name}: {shown}"


def test_both_performers_move(framing, video):
    change = np.abs(np.diff(video, axis=0)).mean(axis=3)  # [pair, y, x]
    still = np.ones((HEIGHT, WIDTH), bool)
    inside = {}
    head, hips = framing["joints"].index("Head"), framing["joints"].index("Hips")
    for name in PERFORMERS:
        joints = np.array(framing["performers"][name]["frames"], np.float64)
        # The head's place on screen against the hips': the body's own motion, not the camera's drift.
        head_from_hips = joints[:, head] - joints[:, hips]
        span = np.ptp(head_from_hips, axis=0)
        assert span.max() > 2.0, f"{name}'s head moves against the hips on screen: {span.round(1)} px"
        left, top, right, bottom = screen_box(joints, MARGIN)
        inside[name] = np.zeros((HEIGHT, WIDTH), bool)
        inside[name][top:bottom, left:right] = True
        still &= ~inside[name]
    for name in PERFORMERS:
        moving = change[:, inside[name]].mean(axis=1)
        assert (moving > 0.2).mean() >= 0.8, f"consecutive frames differ where the {name} is: {moving.round(2)}"
        ratio = change[:, inside[name]].mean() / change[:, still].mean()
        assert ratio > 3, f"what moves is the {name}, not the stage: {ratio:.1f} times the change elsewhere"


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
