"""The Sarasua et al. 2017 piano dataset ("Datasets for the Analysis of Expressive Musical
Gestures", MOCO 2017; Schumann's Traumerei in 4 tempi x 5 styles), which the thesis trained on. It
was not reachable from this project's machines, so its layout is assumed, not checked:

    RECORDING_DIR/            one performance, e.g. Exaggerated_Fast/
        *.c3d | *.csv | *.tsv   the motion: global positions of the body segments at 100 Hz, named
                                as Xsens MVN names them (Pelvis, L3, T12, T8, Neck, Head,
                                Left/RightShoulder, UpperArm, ForeArm, Hand, ...) or by any
                                convention in training.adapters; CSV columns SEGMENT_x/_y/_z
        *.wav                   the audio recorded with it, aligned at its start
        *.mid                   the MIDI (not used)

Exactly one motion file and one audio file must be there. A CSV is read at the dataset's 100 Hz
(a C3D file carries its rate). If the real files differ, convert them to a CSV of this shape or add a
convention to training.adapters.CONVENTIONS.
"""

from pathlib import Path

SARASUA_FPS = 100.0
MOTION_SUFFIXES = (".c3d", ".csv", ".tsv")
AUDIO_SUFFIXES = (".wav", ".flac")


def recording_files(recording: Path):
    """(motion file, audio file) of one recording folder."""
    recording = Path(recording)
    if not recording.is_dir():
        raise ValueError(f"{recording} is not a folder")
    found = {}
    for kind, suffixes in (("motion", MOTION_SUFFIXES), ("audio", AUDIO_SUFFIXES)):
        files = sorted(p for p in recording.iterdir() if p.suffix.lower() in suffixes)
        if len(files) != 1:
            raise ValueError(f"{recording}: expected one {kind} file ({', '.join(suffixes)}), found "
                             f"{len(files)}: {', '.join(p.name for p in files) or 'none'}")
        found[kind] = files[0]
    return found["motion"], found["audio"]
