#!/usr/bin/env python3
"""The README's main command: the demo's pianist performing, rendered to a video with sound.

    tools/cadenza render [MUSIC] [--out DIR] [--seconds N] [--size WxH] [--fps N] [--jobs N]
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

The software renderer draws a frame on one core, so the piece is rendered in --jobs parts at once
(default: the cores this process may use), joined frame for frame. Each part plays the piece from
the start, drawing nothing before its own start (stage.gd's --draw-from), so its performers, camera
and sound are where a single run would have them: under the movie writer a run gives the same frames
every time, and the joined video is the single run's.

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


# What a frame not drawn (before a part's start) costs against one drawn: measured on the demo's
# stage at 1280x720, 35 against 230 CPU-milliseconds.
UNDRAWN_FRAME_COST = 0.15
# A part starts drawing this long before its first frame, so nothing the renderer builds over a
# frame or two (shadow maps) is missing from it.
DRAW_AHEAD_SECONDS = 1.0


def part_starts(length, parts, fps):
    """Where each of `parts` renders of a piece `length` s long starts (seconds, whole frames), so
    that they take about the same time: part i plays s_i s undrawn and s_(i+1) - s_i drawn, so with
    each the same cost C, s_(i+1) = s_i (1 - w) + C, and s_parts = length gives C."""
    w = UNDRAWN_FRAME_COST
    cost = length * w / (1.0 - (1.0 - w) ** parts)
    starts, at = [], 0.0
    for _ in range(parts):
        starts.append(round(at * fps) / fps)
        at = at * (1.0 - w) + cost
    return starts


class Display:
    """An Xvfb display of its own (the server picks a free number and says which): the parts of a
    render draw on it side by side, and no other run's display is taken."""

    def __enter__(self):
        read, write = os.pipe()
        self.server = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1280x720x24",
                                        "-nolisten", "tcp"], pass_fds=(write,), stderr=subprocess.DEVNULL)
        os.close(write)
        with os.fdopen(read) as number:
            display = number.readline().strip()
        if not display:
            sys.exit("render: Xvfb did not start")
        return dict(os.environ, DISPLAY=f":{display}")

    def __exit__(self, *_):
        self.server.terminate()
        self.server.wait()


def play(plays, fps, scratch):
    """Plays the demo scene once for each of `plays` (its user arguments, its movie's path) at once,
    with Godot's movie writer recording every frame; fails with a run's output if one fails."""
    with Display() as env:
        running = []
        for n, (demo_args, movie) in enumerate(plays):
            log = open(scratch / f"play-{n}.log", "w+")
            # The movie writer records at the project's viewport size (1280x720); ffmpeg scales to the size asked.
            command = ["godot", "--path", str(PROJECT), "--rendering-method", "gl_compatibility",
                       "--write-movie", str(movie), "--fixed-fps", str(fps), "--audio-driver", "Dummy",
                       "res://demo/stage.tscn", "--", *demo_args]
            running.append((subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env), log))
        failed = None
        for process, log in running:
            try:
                code = process.wait(timeout=3600)
            except subprocess.TimeoutExpired:
                process.kill()
                code = process.wait()
            log.seek(0)
            if code != 0 and failed is None:
                failed = f"render: godot failed ({code}):\n{log.read()[-4000:]}"
            log.close()
        if failed:
            sys.exit(failed)


def played_in_parts(scene_args, seconds, fps, parts, scratch, name):
    """The `plays` of one performance in `parts` (play()'s list) and how to join them: for each
    part its movie, its framing and the frames it gives, [first, end)."""
    starts = part_starts(seconds, parts, fps)
    ends = starts[1:] + [None]
    plays, pieces = [], []
    for n, (start, end) in enumerate(zip(starts, ends)):
        movie, framing = scratch / f"{name}-{n}.avi", scratch / f"{name}-{n}.json"
        args = [*scene_args, "--framing", str(framing)]
        if start > 0.0:
            args += ["--draw-from", f"{max(0.0, start - DRAW_AHEAD_SECONDS):.4f}"]
        if end is not None:
            args += ["--seconds", f"{end + DRAW_AHEAD_SECONDS:.4f}"]
        plays.append((args, movie))
        pieces.append((movie, framing, round(start * fps), None if end is None else round(end * fps)))
    return plays, pieces


def join_framing(pieces, path):
    """framing.json of a performance rendered in parts: each part's own frames, in order."""
    joined = None
    for _, framing, first, end in pieces:
        part = json.loads(framing.read_text())
        if joined is None:
            joined = {"size": part["size"], "joints": part["joints"],
                      "performers": {name: {key: [] for key in record} for name, record in part["performers"].items()},
                      "regions": {name: [] for name in part["regions"]}}
        for name, record in part["performers"].items():
            for key, values in record.items():
                joined["performers"][name][key] += values[first:end]
        for name, boxes in part["regions"].items():
            joined["regions"][name] += boxes[first:end]
    # The first performer's frames, as a single run writes them (framing.gd).
    joined["frames"] = next(iter(joined["performers"].values()), {"frames": []})["frames"]
    path.write_text(json.dumps(joined))


def joined_streams(pieces, fps, inputs, name):
    """Adds a performance's parts to ffmpeg's `inputs` and returns the filter graph joining them
    into [NAME_v] and [NAME_a]: each part's frames [first, end) and the sound that goes with them."""
    graph, joins = [], ""
    for n, (movie, _, first, end) in enumerate(pieces):
        index = len(inputs) // 2
        inputs += ["-i", str(movie)]
        video = f"start_frame={first}" + ("" if end is None else f":end_frame={end}")
        audio = f"start={first / fps:.6f}" + ("" if end is None else f":end={end / fps:.6f}")
        graph.append(f"[{index}:v]trim={video},setpts=PTS-STARTPTS[{name}_v{n}]")
        graph.append(f"[{index}:a]atrim={audio},asetpts=PTS-STARTPTS[{name}_a{n}]")
        joins += f"[{name}_v{n}][{name}_a{n}]"
    graph.append(f"{joins}concat=n={len(pieces)}:v=1:a=1[{name}_v][{name}_a]")
    return graph


def label(text):
    """ffmpeg's drawtext for a half of the side-by-side video: `text` at its bottom centre."""
    return (f"drawtext=text='{text}':font=Sans:fontsize=h/16:fontcolor=white:borderw=2:bordercolor=black"
            ":x=(w-text_w)/2:y=h-text_h-h/24")


def piece_length(music):
    """The seconds of music the demo plays: the bundled piece's, or MUSIC's (MIDI rendered first)."""
    path = music or PROJECT / "demo" / "music" / "traumerei.wav"
    return float(run(["ffprobe", "-v", "error", "-show_entries", "format=duration", "-of", "csv=p=0",
                      str(path)]).stdout)


def render(music, out, seconds, size, fps, overlay=False, gestures=True, compare=False, jobs=1):
    out.mkdir(parents=True, exist_ok=True)
    print("render: building the extension and the bundled music", flush=True)
    run(["scons", "-C", str(REPO), "-Q", "-j2"])
    run(["godot", "--headless", "--path", str(PROJECT), "--import"])
    with tempfile.TemporaryDirectory(dir=out, prefix=".partial-") as scratch:
        scratch = Path(scratch)
        baked, framing = scratch / "performance.res", scratch / "framing.json"
        scene_args = ["--render"]
        if music and Path(music).suffix.lower() in (".mid", ".midi"):
            # The demo plays audio: MIDI is rendered first by the build machine's FluidSynth tool.
            rendered = scratch / "music.wav"
            run([str(REPO / "build" / "tools" / "cadenza-render"), str(Path(music).resolve()), "--out", str(rendered),
                 "--quiet"])
            music = rendered
        if music:
            scene_args += ["--music", str(Path(music).resolve())]
        length = piece_length(music)
        if seconds:
            scene_args += ["--seconds", str(seconds)]
            length = min(length, seconds)
        # --compare plays the scene again on the same frame clock without the gestures (nor the
        # overlay, which shows what they follow): the halves differ by them alone.
        looks = [("on", [*([] if gestures else ["--no-gestures"]), *(["--overlay"] if overlay else [])])]
        if compare:
            looks.append(("off", ["--no-gestures"]))
        parts = max(1, jobs // len(looks))
        print(f"render: playing the demo with the movie writer (Xvfb, software OpenGL), {parts * len(looks)} "
              f"part{'s' if parts * len(looks) > 1 else ''} at once", flush=True)
        plays, performances = [], []
        for name, look_args in looks:
            looked, pieces = played_in_parts([*scene_args, *look_args], length, fps, parts, scratch, name)
            plays += looked
            performances.append((name, pieces))
        plays[0][0].extend(["--bake", str(baked)])  # the first part bakes the gestures, before it plays
        play(plays, fps, scratch)
        join_framing(performances[0][1], framing)
        scale_framing(framing, size)
        scale = f"scale={size[0]}:{size[1]}:flags=lanczos"
        inputs, graph = [], []
        for name, pieces in performances:
            graph += joined_streams(pieces, fps, inputs, name)
            graph.append(f"[{name}_v]{scale}" + (f",{label('gestures ' + name)}" if compare else "") + f"[{name}]")
        if compare:
            graph += ["[on][off]hstack[v]", "[off_a]anullsink"]  # the sound of one half is enough
        picture = [*inputs, "-filter_complex", ";".join(graph), "-map", "[v]" if compare else "[on]",
                   "-map", "[on_a]"]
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
    parser.add_argument("--jobs", type=int, default=len(os.sched_getaffinity(0)),
                        help="Godot processes rendering at once (default: the cores this process may use)")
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
    for tool in ("scons", "godot", "Xvfb", "ffmpeg", "ffprobe"):
        if shutil.which(tool) is None:
            sys.exit(f"render: {tool} is missing: run this through tools/cadenza render")
    if options.compare and not options.gestures:
        parser.error("--compare already renders the gestures off beside them: leave out --no-gestures")
    if options.jobs < 1:
        parser.error("--jobs must be at least 1")
    length, made = render(options.music, options.out, options.seconds, options.size, options.fps,
                          options.overlay, options.gestures, options.compare, options.jobs)
    print(f"render: {length:.1f} s of video")
    for path in made:
        print(f"  {path}")


if __name__ == "__main__":
    main()
