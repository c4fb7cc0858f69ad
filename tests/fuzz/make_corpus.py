#!/usr/bin/env python3
"""Writes the seed corpora of the model, profile and WAV fuzzers (tests/fuzz/fuzz_model.cpp,
fuzz_profile.cpp, fuzz_wav.cpp) into tests/fuzz/corpus/{model,profile,wav}/.

    python3 tests/fuzz/make_corpus.py

The seeds are small and committed; libFuzzer grows its own corpus from them in build/fuzz/corpus/.
"""

import math
import struct
import sys
from pathlib import Path

CORPUS = Path(__file__).resolve().parent / "corpus"


def model_seeds():
    """fuzz_model reads its input as choices, zeros meaning "as the format says": after the three
    sizes come 42 bytes per channel and 43 more for the weights (224 or more: the next four bytes
    are the weight, as a float), then the four tensors' types. These pick a few shapes of a valid
    model and a few of the faults the checks are for."""
    nan = struct.pack(">f", math.nan)
    return {
        # 1 channel, state 1, one character: a model that follows the format.
        "valid": bytes(64),
        # 3 channels, state 5, three characters.
        "three_characters": bytes([2, 4, 2]) + bytes(64),
        # The first weight NaN (a byte under 32 takes the next four as a float).
        "nan_weight": bytes([1, 2, 1, 224]) + nan + bytes(64),
        # Every joint of the rest pose at the hips.
        "rest_pose_collapsed": bytes([0, 0, 0]) + bytes(85 + 12) + bytes([210]) + bytes(16),
        # The features input with a dimension of 2^40.
        "huge_dimension": bytes([0, 0, 0]) + bytes(85) + bytes([0x00, 0, 222]) + bytes(32),
        # The features input as int64.
        "int64_features": bytes([0, 0, 0]) + bytes(85) + bytes([0x80, 0, 0, 7]) + bytes(32),
        # The joints output unnamed-as-required: a name from the input.
        "misnamed_joints": bytes([0, 0, 0]) + bytes(85) + bytes(6) + bytes([0x1F, 0, 0, 3]) + b"xyz" + bytes(32),
    }


def profile_seeds():
    return {
        "defaults": "version = 1\n",
        "some_fields": "# a comment\nversion = 1\nmix.learned = 0.5\nhead_bob.depth_degrees = 8  # deeper\n"
                       "sway.period_beats = 4\nphrase.seed = 17\n",
        "out_of_range": "version = 1\nsway.amplitude_degrees = 99\n",
        "unknown_and_bad": "version = 1\nnot.a_field = 1\nmix.head = nan\n",
        "no_version": "mix.learned = 1\n",
        "windows_lines": "version = 1\r\nmix.torso = 0.25\r\n\r\n",
    }


def wav(channels, rate, bits, frames, float_format=False, extensible=False):
    """A WAV file of `frames` frames of a 440 Hz tone; the first byte is fuzz_wav's read size."""
    width = bits // 8
    samples = bytearray()
    for i in range(frames):
        value = 0.5 * math.sin(2 * math.pi * 440 * i / rate)
        for c in range(channels):
            v = value * (1 - 0.1 * c)
            if float_format:
                samples += struct.pack("<f" if bits == 32 else "<d", v)
            elif bits == 8:
                samples += bytes([int(128 + v * 127)])
            else:
                samples += int(v * (2 ** (bits - 1) - 1)).to_bytes(width, "little", signed=True)
    tag = 3 if float_format else 1
    if extensible:
        fmt = struct.pack("<HHIIHHHHI", 0xFFFE, channels, rate, rate * channels * width, channels * width, bits, 22,
                          bits, 0) + struct.pack("<H", tag) + bytes(14)
    else:
        fmt = struct.pack("<HHIIHH", tag, channels, rate, rate * channels * width, channels * width, bits)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(samples)) + samples
    return bytes([16]) + b"RIFF" + struct.pack("<I", len(body)) + body


def wav_seeds():
    return {
        "mono_u8_8000": wav(1, 8000, 8, 200),
        "stereo_s16_44100": wav(2, 44100, 16, 300),
        "six_s24_48000": wav(6, 48000, 24, 100),
        "eight_f32_192000_extensible": wav(8, 192000, 32, 60, float_format=True, extensible=True),
        "mono_f64_22050": wav(1, 22050, 64, 100, float_format=True),
        "stereo_s32_96000_extensible": wav(2, 96000, 32, 80, extensible=True),
    }


def main():
    for target, seeds in (("model", model_seeds()), ("profile", profile_seeds()), ("wav", wav_seeds())):
        folder = CORPUS / target
        folder.mkdir(parents=True, exist_ok=True)
        for name, content in seeds.items():
            (folder / name).write_bytes(content.encode() if isinstance(content, str) else content)
        print(f"wrote {len(seeds)} seeds to {folder}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
