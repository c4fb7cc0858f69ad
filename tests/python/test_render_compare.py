"""tools/render_demo.py's --compare (gestures on and off side by side) and --overlay (what the motion
follows, on screen), on the first seconds of the bundled piece at a small size: the side-by-side
video's halves are the same frames but for the gestures, and the overlay shows only when asked."""

import json
import re
import subprocess

import numpy as np
import pytest

from conftest import REPO, render_demo

SECONDS = 4.0
WIDTH, HEIGHT = 320, 180
# What the same frames differ by when encoded in two videos (mean absolute difference, 0-255, a
# frame; the camera drifting, the off half against the plain render measured 1.8 at most).
CODEC_NOISE = 3.0
# The rows above the side-by-side video's labels (at the bottom of each half).
ABOVE_LABELS = slice(0, int(HEIGHT * 0.8))


def render(out, *options):
    render_demo(out, SECONDS, (WIDTH, HEIGHT), *options)
    return out


def frames(path, width):
    """Every frame of the video, as an array [frame, y, x, rgb]."""
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
                         capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(-1, HEIGHT, width, 3).astype(np.float32)


@pytest.fixture(scope="module")
def videos(tmp_path_factory):
    """The side-by-side video's halves, a plain render without the gestures and one with the overlay."""
    root = tmp_path_factory.mktemp("compare")
    compare = render(root / "compare", "--compare")
    side_by_side = frames(compare / "performance.mp4", 2 * WIDTH)
    streams = json.loads(subprocess.run(
        ["ffprobe", "-v", "error", "-show_streams", "-of", "json", str(compare / "performance.mp4")],
        capture_output=True, text=True, check=True).stdout)["streams"]
    return {
        "streams": {stream["codec_type"]: stream for stream in streams},
        "on": side_by_side[:, :, :WIDTH],
        "off": side_by_side[:, :, WIDTH:],
        "framing": json.loads((compare / "framing.json").read_text()),
        "no_gestures": frames(render(root / "no-gestures", "--no-gestures") / "performance.mp4", WIDTH),
        "overlay": frames(render(root / "overlay", "--overlay") / "performance.mp4", WIDTH),
    }


def overlay_rect(name):
    """One of overlay.gd's boxes (in the 1280x720 viewport), scaled to the video, as slices [y, x]."""
    source = (REPO / "godot_project" / "demo" / "overlay.gd").read_text()
    x, y, w, h = map(float, re.search(rf"const {name} := Rect2\(([^)]*)\)", source).group(1).split(","))
    scale = WIDTH / 1280
    return slice(round(y * scale), round((y + h) * scale)), slice(round(x * scale), round((x + w) * scale))


def per_frame(difference):
    return difference.mean(axis=tuple(range(1, difference.ndim)))


def test_the_halves_are_labelled_and_as_long_as_the_renders(videos):
    assert videos["streams"]["audio"]["codec_name"] == "aac", "one video with the sound"
    assert (videos["streams"]["video"]["width"], videos["streams"]["video"]["height"]) == (2 * WIDTH, HEIGHT)
    assert len(videos["on"]) == len(videos["no_gestures"]) == len(videos["overlay"])
    assert len(videos["on"]) >= SECONDS * 30
    # The labels, white on black at the bottom of each half, are what the off half adds to the plain render.
    label = (slice(None), slice(ABOVE_LABELS.stop, HEIGHT), slice(int(WIDTH * 0.3), int(WIDTH * 0.7)))
    added = np.abs(videos["off"][label] - videos["no_gestures"][label]).mean()
    assert added > 2 * CODEC_NOISE, f"a label on the off half: {added:.2f}"


def test_the_off_half_is_a_render_without_the_gestures(videos):
    difference = per_frame(np.abs(videos["off"][:, ABOVE_LABELS] - videos["no_gestures"][:, ABOVE_LABELS]))
    assert difference.max() < CODEC_NOISE, f"the same frames, but for the codec: {difference.max():.2f}"


def performers_region(framing):
    """Where the performers are on screen: the box of each one's joints over every frame, with a margin."""
    assert framing["size"] == [WIDTH, HEIGHT]
    inside = np.zeros((HEIGHT, WIDTH), bool)
    for performer in framing["performers"].values():
        joints = np.array(performer["frames"], np.float64)  # [frame, joint, xy], the on half's pixels
        left, top = np.maximum(joints.min(axis=(0, 1)) - 10, 0).astype(int)
        right, bottom = np.minimum(joints.max(axis=(0, 1)) + 10, [WIDTH, HEIGHT]).astype(int)
        inside[top:bottom, left:right] = True
    inside[ABOVE_LABELS.stop:] = False
    return inside


def test_the_on_half_differs_from_it_where_the_performers_are(videos):
    inside = performers_region(videos["framing"])
    change = np.abs(videos["on"] - videos["no_gestures"]).mean(axis=3)  # [frame, y, x]
    on_performers = change[:, inside].mean(axis=1)
    # The gestures start from the seated pose: the first half second may still match it.
    moving = on_performers[15:]
    assert (moving > CODEC_NOISE).mean() >= 0.8, f"the gestures show where the performers are: {moving.round(1)}"
    outside = np.zeros((HEIGHT, WIDTH), bool)
    outside[ABOVE_LABELS] = True
    outside &= ~inside
    # Away from them, their shadows and the light they reflect change a little too.
    assert change[:, inside].mean() > 2 * change[:, outside].mean(), "what differs is the performers, not the stage"


def test_the_overlay_shows_only_when_asked(videos):
    light = overlay_rect("LIGHT_RECT")
    # The middle of the light's disc, clear of its edge.
    centre_y, centre_x = (light[0].start + light[0].stop) // 2, (light[1].start + light[1].stop) // 2
    disc = (slice(centre_y - 2, centre_y + 3), slice(centre_x - 2, centre_x + 3))
    lit = videos["overlay"][(slice(None), *disc)].mean(axis=(1, 2, 3))
    plain = videos["on"][(slice(None), *disc)].mean(axis=(1, 2, 3))
    # It flashes on the beats: bright then dark again, more than once in the seconds rendered.
    middle = (lit.max() + lit.min()) / 2
    flashes = np.count_nonzero((lit[1:] > middle) & (lit[:-1] <= middle))
    assert lit.max() - lit.min() > 60, f"the light flashes: {lit.round()}"
    assert flashes >= 2, f"on more than one beat: {lit.round()}"
    # Without --overlay the same frames show the stage there, unchanging.
    assert plain.max() - plain.min() < 3 * CODEC_NOISE, f"no light without --overlay: {plain.round()}"
    assert np.abs(lit - plain).mean() > 5 * CODEC_NOISE, "the light is not the stage behind it"
    # And the overlay adds nothing to the stage: away from its boxes and name (and from the performers,
    # whose poses two renders may place a little differently) the frames are the same.
    meter = overlay_rect("METER_RECT")
    away = np.zeros((HEIGHT, WIDTH), bool)
    away[ABOVE_LABELS] = True
    away[: light[0].stop + HEIGHT // 8, : meter[1].stop + 4] = False
    away &= ~performers_region(videos["framing"])
    difference = per_frame(np.abs(videos["overlay"] - videos["on"])[:, away])
    assert difference.max() < CODEC_NOISE, f"the overlay draws nothing else: {difference.max():.2f}"
