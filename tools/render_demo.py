#!/usr/bin/env python3
"""The README's main command: the demo's pianist performing, rendered to a video with sound.

    tools/cadenza render [MUSIC] [--out DIR] [--seconds N] [--size WxH] [--fps N]
                         [--overlay] [--no-gestures | --compare]

MUSIC is an audio (.wav, .ogg, .mp3) or MIDI (.mid) file; without one, the bundled Träumerei.
Builds the extension (and the bundled piece's audio), imports the Godot project, then plays the demo
scene under Xvfb with Godot's movie writer (every frame rendered, the sound mixed in step with
them, so motion and music stay in sync whatever the machine's speed), and makes of it:

    DIR/performance.mp4     the video, H.264 with AAC sound
    DIR/performance.res     the gestures baked to an Animation (loads in any Godot project)
    DIR/still-N.png         stills at a quarter, half and three quarters of the way
    DIR/framing.json        where the pianist's joints are on screen, frame by frame

--overlay shows what the motion follows (godot_project/demo/overlay.gd): a light flashing on the
beats, a loudness meter and the preset's name. --no-gestures renders the performers' poses alone.
--compare renders the piece twice on the same frame clock, with the gestures and without them (nor
the overlay), and puts the two side by side, labelled: the video is twice --size wide, its left half
the gestures, framing.json that half's joints.

DIR defaults to build/render/ and must be inside the repository (all the toolchain sees; music
from elsewhere is copied in by tools/cadenza). Each file appears whole or not at all. Runs inside the toolchain
(tools/cadenza render provisions it); needs no GPU (Mesa's software OpenGL).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PROJECT = REPO / "godot_project"
STILL_FRACTIONS = (0.25, 0.5, 0.75)


def run(command, **kwargs):
    """Runs `command`, failing with its output when it fails."""
    done = subprocess.run(command, capture_output=True, text=True, **kwargs)
    if done.returncode != 0:
        sys.exit(f"render: {command[0]} failed ({done.returncode}):\n{done.stdout[-4000:]}{done.stderr[-4000:]}")
    return done


def scale_framing(path, size):
    """framing.json's pixels are the rendered frame's; the video is scaled to `size`."""
    framing = json.loads(path.read_text())
    sx, sy = size[0] / framing["size"][0], size[1] / framing["size"][1]

    def scaled(pixels):
        """An [x, y] pixel, or lists of them nested to any depth (framing.gd's layout), scaled."""
        if pixels and isinstance(pixels[0], (int, float)):
            return [round(pixels[0] * sx, 1), round(pixels[1] * sy, 1)]
        return [scaled(p) for p in pixels]

    framing["frames"] = scaled(framing["frames"])
    for performer in framing.get("performers", {}).values():
        performer["frames"], performer["nose"] = scaled(performer["frames"]), scaled(performer["nose"])
    framing["regions"] = {name: scaled(boxes) for name, boxes in framing.get("regions", {}).items()}
    framing["size"] = list(size)
    path.write_text(json.dumps(framing))


def play(movie, demo_args, fps):
    """The demo scene under Xvfb with Godot's movie writer, recording every frame to `movie`."""
    # The movie writer records at the project's viewport size (1280x720); ffmpeg scales to the size asked.
    run(
        ["xvfb-run", "-a", "-s", "-screen 0 1280x720x24",
         "godot", "--path", str(PROJECT), "--rendering-method", "gl_compatibility",
         "--write-movie", str(movie), "--fixed-fps", str(fps),
         "--audio-driver", "Dummy", "res://demo/stage.tscn", "--", *demo_args],
        timeout=3600,
    )


def label(text):
    """ffmpeg's drawtext for a half of the side-by-side video: `text` at its bottom centre."""
    return (f"drawtext=text='{text}':font=Sans:fontsize=h/16:fontcolor=white:borderw=2:bordercolor=black"
            ":x=(w-text_w)/2:y=h-text_h-h/24")


def render(music, out, seconds, size, fps, overlay=False, gestures=True, compare=False):
    out.mkdir(parents=True, exist_ok=True)
    print("render: building the extension and the bundled music", flush=True)
    run(["scons", "-C", str(REPO), "-Q", "-j2"])
    run(["godot", "--headless", "--path", str(PROJECT), "--import"])
    with tempfile.TemporaryDirectory(dir=out, prefix=".partial-") as scratch:
        scratch = Path(scratch)
        movie, baked, framing = scratch / "movie.avi", scratch / "performance.res", scratch / "framing.json"
        scene_args = ["--render"]
        if music and Path(music).suffix.lower() in (".mid", ".midi"):
            # The demo plays audio: MIDI is rendered first by the build machine's FluidSynth tool.
            rendered = scratch / "music.wav"
            run([str(REPO / "build" / "tools" / "cadenza-render"), str(Path(music).resolve()), "--out", str(rendered),
                 "--quiet"])
            music = rendered
        if music:
            scene_args += ["--music", str(Path(music).resolve())]
        if seconds:
            scene_args += ["--seconds", str(seconds)]
        print("render: playing the demo with the movie writer (Xvfb, software OpenGL)", flush=True)
        play(movie, [*scene_args, "--bake", str(baked), "--framing", str(framing)]
             + (["--overlay"] if overlay else []) + ([] if gestures else ["--no-gestures"]), fps)
        scale_framing(framing, size)
        scale = f"scale={size[0]}:{size[1]}:flags=lanczos"
        if compare:
            # The same scene on the same frame clock without the gestures (nor the overlay, which shows
            # what they follow): the halves differ by them alone.
            print("render: playing it again without the gestures", flush=True)
            no_gestures_movie = scratch / "no-gestures.avi"
            play(no_gestures_movie, [*scene_args, "--no-gestures"], fps)
            picture = ["-i", str(movie), "-i", str(no_gestures_movie), "-filter_complex",
                       f"[0:v]{scale},{label('gestures on')}[on];[1:v]{scale},{label('gestures off')}[off];"
                       "[on][off]hstack[v]", "-map", "[v]", "-map", "0:a"]
        else:
            picture = ["-i", str(movie), "-vf", scale]
        video = scratch / "performance.mp4"
        # x264's veryfast: about half medium's time for 1.5 dB less PSNR; at 46 dB, the frames as rendered.
        run(["ffmpeg", "-v", "error", "-y", *picture, "-c:v", "libx264", "-preset", "veryfast",
             "-crf", "20", "-pix_fmt", "yuv420p", "-c:a", "aac", "-b:a", "160k", "-movflags", "+faststart",
             str(video)])
        length = float(run(["ffprobe", "-v", "error", "-show_entries", "format=duration", "-of", "csv=p=0",
                            str(video)]).stdout)
        stills = []
        for n, fraction in enumerate(STILL_FRACTIONS, 1):
            still = scratch / f"still-{n}.png"
            run(["ffmpeg", "-v", "error", "-y", "-ss", f"{fraction * length:.3f}", "-i", str(video),
                 "-frames:v", "1", str(still)])
            stills.append(still)
        made = []
        for path in [video, baked, framing, *stills]:
            final = out / path.name
            os.replace(path, final)
            made.append(final)
    return length, made


def size_of(text):
    width, _, height = text.partition("x")
    return int(width), int(height)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("music", nargs="?", help="audio or MIDI file (default: the bundled Träumerei)")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "render")
    parser.add_argument("--seconds", type=float, default=0.0, help="render only the first N seconds")
    parser.add_argument("--size", type=size_of, default=(1280, 720), help="WxH, default 1280x720")
    parser.add_argument("--fps", type=int, default=30)
    parser.add_argument("--overlay", action="store_true",
                        help="show the beat, the loudness and the preset's name over the picture")
    parser.add_argument("--no-gestures", dest="gestures", action="store_false",
                        help="the performers' poses alone, the modifiers off")
    parser.add_argument("--compare", action="store_true",
                        help="gestures on (left) and off (right) side by side, each half --size")
    options = parser.parse_args()
    options.out = options.out.resolve()
    if options.music and not Path(options.music).is_file():
        parser.error(f"{options.music} is not a file")
    for tool in ("scons", "godot", "xvfb-run", "ffmpeg", "ffprobe"):
        if shutil.which(tool) is None:
            sys.exit(f"render: {tool} is missing: run this through tools/cadenza render")
    if options.compare and not options.gestures:
        parser.error("--compare already renders the gestures off beside them: leave out --no-gestures")
    length, made = render(options.music, options.out, options.seconds, options.size, options.fps,
                          options.overlay, options.gestures, options.compare)
    print(f"render: {length:.1f} s of video")
    for path in made:
        print(f"  {path}")


if __name__ == "__main__":
    main()
