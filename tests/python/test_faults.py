"""Faults injected from outside Godot: the addon copied into a project of its own with its
onnxruntime missing, broken or of another version; a bake whose target folder is read-only, full,
or over the process's file-size limit; and audio files of 1 to 8 channels at 8 to 192 kHz through
the command line. Each must give one clear message, keep the rest working and leave no half-written
file. (The faults inside a running scene are tests/godot/test_faults.gd.)"""

import os
import re
import resource
import shutil
import signal
import subprocess
import wave
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
GODOT = os.environ.get("GODOT", "godot")
ADDON = REPO / "godot_project" / "addons" / "cadenza"
LIBRARY = "libonnxruntime.so.1.23.2"
ERROR_LINE = re.compile(r"^\s*(SCRIPT )?(ERROR|WARNING)")

# Three characters to a click track, two with the shipped model; prints each one's travel and
# configuration warnings, then quits.
PERFORM = """extends SceneTree
const ClickTrack := preload("res://click_track.gd")
var _skeletons: Array[Skeleton3D] = []
var _last := {}
var _travel := {}


func _initialize() -> void:
	await process_frame  # the root is in the tree from the first frame on
	var player := AudioStreamPlayer.new()
	player.stream = ClickTrack.make(120.0, 6.0)
	root.add_child(player)
	for k in 3:
		var skeleton := Skeleton3D.new()
		CadenzaHumanoid.build_skeleton(skeleton, 1.75)
		root.add_child(skeleton)
		var modifier := MusicGestureModifier3D.new()
		modifier.name = "Modifier"
		if k < 2:
			modifier.model = load("res://addons/cadenza/models/default.onnx")
		skeleton.add_child(modifier)
		modifier.source = modifier.get_path_to(player)
		_skeletons.append(skeleton)
		_travel[k] = 0.0
		skeleton.skeleton_updated.connect(_measure.bind(k))
	player.play()
	await create_timer(3.0).timeout
	for k in 3:
		var warnings: PackedStringArray = _skeletons[k].get_node("Modifier")._get_configuration_warnings()
		print("character %d: travel %.3f degrees; warnings: %s" % [k, _travel[k], " | ".join(warnings)])
	player.stop()
	await create_timer(0.2).timeout
	quit()


func _measure(k: int) -> void:
	var skeleton := _skeletons[k]
	var poses := []
	for bone in skeleton.get_bone_count():
		poses.append(skeleton.get_bone_pose_rotation(bone))
	if _last.has(k):
		for bone in poses.size():
			_travel[k] += rad_to_deg(_last[k][bone].angle_to(poses[bone]))
	_last[k] = poses
"""

# Bakes a modifier's gestures to the click track into ARGV's file (overwriting), then prints what
# bake_to_file returned.
BAKE = """extends SceneTree
const ClickTrack := preload("res://click_track.gd")
const Bake := preload("res://addons/cadenza/bake.gd")


func _initialize() -> void:
	await process_frame  # the root is in the tree from the first frame on
	var skeleton := Skeleton3D.new()
	CadenzaHumanoid.build_skeleton(skeleton, 1.75)
	root.add_child(skeleton)
	var player := AudioStreamPlayer.new()
	player.stream = ClickTrack.make(120.0, 10.0)
	skeleton.add_child(player)
	var modifier := MusicGestureModifier3D.new()
	skeleton.add_child(modifier)
	modifier.source = modifier.get_path_to(player)
	var error := Bake.bake_to_file(modifier, OS.get_cmdline_user_args()[0], 30, true)
	print("bake: %s" % error_string(error))
	quit()
"""


def godot(project, *args, preexec_fn=None, wrap=()):
    proc = subprocess.run([*wrap, GODOT, "--headless", "--audio-driver", "Dummy", "--path", str(project), *args],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300,
                          preexec_fn=preexec_fn)
    return proc.returncode, proc.stdout


def complaints(out):
    return [line for line in out.splitlines() if ERROR_LINE.match(line)]


@pytest.fixture()
def project(tmp_path):
    """The built addon (this platform's libraries only) in a project of its own, outside the repository."""
    folder = tmp_path / "game"
    folder.mkdir()
    (folder / "project.godot").write_text('config_version=5\n\n[application]\n\nconfig/name="Faults"\n'
                                          'config/features=PackedStringArray("4.6")\n')
    shutil.copytree(ADDON, folder / "addons" / "cadenza", ignore=shutil.ignore_patterns("*.dll", "*.dylib"))
    (folder / ".godot").mkdir()
    (folder / ".godot" / "extension_list.cfg").write_text("res://addons/cadenza/cadenza.gdextension\n")
    shutil.copy2(REPO / "tests" / "godot" / "click_track.gd", folder / "click_track.gd")
    (folder / "perform.gd").write_text(PERFORM)
    (folder / "bake.gd").write_text(BAKE)
    return folder


def travels(out):
    found = re.findall(r"character (\d): travel ([0-9.]+) degrees; warnings: (.*)$", out, re.M)
    assert len(found) == 3, out
    return [float(travel) for _, travel, _ in found], [warnings for _, _, warnings in found]


def older_onnxruntime(path):
    """A library that answers as an onnxruntime older than the API Cadenza needs does: its
    OrtGetApiBase()->GetApi(version) gives null for any version it does not know."""
    source = path.with_suffix(".c")
    source.write_text("""
typedef struct OrtApi OrtApi;
typedef struct { const OrtApi *(*GetApi)(unsigned version); const char *(*GetVersionString)(void); } OrtApiBase;
static const OrtApi *get_api(unsigned version) { (void)version; return 0; } /* Cadenza asks for 23 */
static const char *version_string(void) { return "1.16.3"; }
static const OrtApiBase base = {get_api, version_string};
const OrtApiBase *OrtGetApiBase(void) { return &base; }
""")
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", str(path), str(source)], check=True)
    source.unlink()


def test_with_its_own_onnxruntime_every_character_moves_and_nothing_complains(project):
    code, out = godot(project, "-s", "res://perform.gd")
    moved, warnings = travels(out)
    assert code == 0 and not complaints(out), out
    assert all(travel > 5.0 for travel in moved), moved
    assert warnings == ["", "", ""], warnings


@pytest.mark.parametrize("fault, message", [
    ("missing", f"cannot open onnxruntime: {{bin}}/{LIBRARY}: cannot open shared object file"),
    ("not a library", f"cannot open onnxruntime: {{bin}}/{LIBRARY}: file too short"),
    ("another library", f"'{{bin}}/{LIBRARY}' is no onnxruntime (no OrtGetApiBase)"),
    ("an older version", "onnxruntime 1.16.3 beside this module is older than the API this build needs"),
])
def test_without_a_usable_onnxruntime_the_procedural_gestures_go_on_with_one_message(project, fault, message):
    library = project / "addons" / "cadenza" / "bin" / LIBRARY
    library.unlink()
    if fault == "not a library":
        library.write_bytes(b"")
    elif fault == "another library":
        shutil.copy2("/lib/x86_64-linux-gnu/libz.so.1", library)  # a real shared library, of zlib
    elif fault == "an older version":
        older_onnxruntime(library)
    message = message.format(bin=library.parent)
    code, out = godot(project, "-s", "res://perform.gd")
    moved, warnings = travels(out)
    assert code == 0, out
    said = complaints(out)
    assert len(said) == 1 and message in said[0], "\n".join(said) or out
    assert "procedural gestures carry on" in said[0]
    assert all(travel > 5.0 for travel in moved), f"every character moves: {moved}"
    assert message in warnings[0] and message in warnings[1] and warnings[2] == "", warnings


def bake(project, target, preexec_fn=None, wrap=()):
    code, out = godot(project, "-s", "res://bake.gd", "--", str(target), preexec_fn=preexec_fn, wrap=wrap)
    result = re.search(r"^bake: (.*)$", out, re.M)
    assert code == 0 and result, out
    return result[1], out


def mounted(folder, options, then=""):
    """A command prefix that runs Godot with a tmpfs of `options` on `folder` (its own mount
    namespace: nothing stays mounted), after the shell commands `then`; when Godot has quit it
    prints what the folder holds ("left: NAMES") and the target's first line ("kept: LINE")."""
    return ["unshare", "--mount", "--propagation", "unchanged", "sh", "-c",
            f'mount -t tmpfs -o {options} cadenza-faults "{folder}" || exit 1; {then} "$@"; code=$?; '
            f'echo "left: $(ls -A "{folder}" | tr "\\n" " ")"; echo "kept: $(head -n 1 "{folder}/dance.res")"; '
            'exit $code', "sh"]


def can_mount(tmp_path):
    return subprocess.run(mounted(tmp_path, "size=64k") + ["true"], capture_output=True).returncode == 0


def test_a_bake_into_a_folder_it_cannot_write_fails_clearly_and_leaves_no_file(project, tmp_path):
    """The ways a write fails: a file-size limit (RLIMIT_FSIZE, as `ulimit -f`: half the bake), and
    where mounting is allowed (tools/cadenza runs as root) a read-only tmpfs, a full one (48 KiB)
    and one that fills on the bake's last page. The previous target stays as it was, and nothing
    else is left beside it."""
    folder = tmp_path / "out"
    folder.mkdir()
    old = b"the previous bake\n"
    (tmp_path / "old.res").write_bytes(old)
    target = folder / "dance.res"
    # It bakes where it can write: the size of a bake, and the proof that the others fail for their fault.
    result, out = bake(project, target)
    assert result == "OK" and not complaints(out), out
    size = target.stat().st_size
    print(f"a bake of 10 s at 30 fps: {size} bytes")
    assert size > 100_000, size
    target.unlink()

    def limit_file_size():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # write() fails with EFBIG rather than the signal killing Godot
        resource.setrlimit(resource.RLIMIT_FSIZE, (size // 2, size // 2))

    cases = {"file-size limit": dict(preexec_fn=limit_file_size)}
    if can_mount(tmp_path):
        copy_old = f'cp "{tmp_path}/old.res" "{target}";'
        cases["read-only"] = dict(wrap=mounted(folder, "size=1m", copy_old + f' mount -o remount,ro "{folder}";'))
        cases["full"] = dict(wrap=mounted(folder, "size=48k", copy_old))
        # Full on the bake's last page (the previous file takes one): the last kilobytes can stay in
        # the C library's buffer until the file is closed.
        cases["full at the end"] = dict(wrap=mounted(folder, f"size={-(-size // 4096) * 4096}", copy_old))
    else:
        print("no tmpfs (mount is not permitted here): the read-only and full-disk cases are not run")
    for case, how in cases.items():
        if "preexec_fn" in how:
            target.write_bytes(old)
        result, out = bake(project, target, **how)
        assert result != "OK", f"{case}: {out}"
        said = complaints(out)
        assert any(f"Cadenza: cannot write '{target}'" in line for line in said), f"{case}: {out}"
        if "preexec_fn" in how:
            left, kept = " ".join(p.name for p in folder.iterdir()), target.read_text().splitlines()[0]
        else:  # the tmpfs has gone with Godot: what it held was printed
            left, kept = re.search(r"^left: (.*?) ?$", out, re.M)[1], re.search(r"^kept: (.*)$", out, re.M)[1]
        assert left == "dance.res" and kept == old.decode().strip(), f"{case}: left {left!r}, kept {kept!r}"
        print(f"{case}: {said[-1].strip()}")


def clicks(rate, channels, seconds=12.0, bpm=120):
    rng = np.random.default_rng(1)
    t = np.arange(int(rate * seconds)) / rate
    since = np.mod(t, 60 / bpm)
    mono = (np.where(since < 0.02, 0.6 * np.exp(-since / 0.004), 0.0) + 0.001) * rng.standard_normal(t.size)
    # Each channel a little quieter than the one before, as a spread-out mix would be.
    return np.stack([mono * (1 - 0.08 * c) for c in range(channels)], axis=1)


def write_wav(path, samples, rate):
    with wave.open(str(path), "wb") as w:
        w.setnchannels(samples.shape[1])
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(np.round(np.clip(samples, -1, 1) * 32767).astype("<i2").tobytes())


def gestures(cli, wav, out):
    return subprocess.run([str(cli), "gestures", str(wav), "--out", str(out), "--quiet"], capture_output=True,
                          text=True, timeout=120)


# A nod is faster than this; the slower drift of posture, lift and breath (which, lifted by the
# relative dynamics, can rival the nod on a click track's noise floor) is not what is asked about.
NOD_FLOOR_HZ = 1.0


def nods(cli, wav, out):
    """The head's pitch once the beat clock has locked (from 4 s): its strongest rhythm in Hz above
    NOD_FLOOR_HZ and its range in degrees."""
    proc = gestures(cli, wav, out)
    assert proc.returncode == 0, proc.stderr
    with open(out) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.all(np.isfinite(data))
    head = data[400:, header.index("Head_x")]
    spectrum = np.abs(np.fft.rfft(head - head.mean()))
    frequencies = np.fft.rfftfreq(head.size, 0.01)
    fast = frequencies >= NOD_FLOOR_HZ
    return float(frequencies[fast][np.argmax(spectrum[fast])]), float(head.max() - head.min())


def test_audio_of_1_to_8_channels_at_8_to_192_khz_nods_on_the_beat_or_is_refused(cli, tmp_path):
    """The command line reads WAV itself, any channel count, downmixed; the feature engine takes
    8 to 192 kHz and refuses other rates, writing nothing."""
    for channels in (1, 2, 6, 8):
        for rate in (8000, 22050, 44100, 96000, 192000):
            wav = tmp_path / f"{channels}_{rate}.wav"
            write_wav(wav, clicks(rate, channels), rate)
            rhythm, depth = nods(cli, wav, tmp_path / "g.csv")
            print(f"{channels} channels at {rate} Hz: the head nods at {rhythm:.2f} Hz, {depth:.1f} degrees deep")
            assert rhythm == pytest.approx(2.0, abs=0.1) and depth > 0.5, (channels, rate, rhythm, depth)
            wav.unlink()
        for rate in (4000, 384000):
            wav = tmp_path / f"{channels}_{rate}.wav"
            write_wav(wav, clicks(rate, channels, seconds=1.0), rate)
            out = tmp_path / "refused.csv"
            proc = gestures(cli, wav, out)
            assert proc.returncode == 1 and f"sample rate {rate} Hz is outside 8000..192000 Hz" in proc.stderr, \
                proc.stderr
            assert not out.exists() and not Path(str(out) + ".partial").exists()
