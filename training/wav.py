"""16-bit PCM WAV: the one reader and writer of the training scripts and the Python tests."""

import wave

import numpy as np


def write_wav(path, samples, sr: int) -> np.ndarray:
    """Writes `samples` (floats in -1..1; 1-D for mono, or frames x channels) to `path` as 16-bit PCM
    at `sr` Hz, scaled by 32768 and clipped to what 16 bits hold. Returns the samples as the file
    holds them (what a decoder gives back), float64 in the shape given."""
    data = np.asarray(samples, dtype=np.float64)
    frames = data[:, None] if data.ndim == 1 else data
    pcm = np.round(np.clip(frames, -1.0, 32767 / 32768) * 32768).astype("<i2")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(pcm.shape[1])
        w.setsampwidth(2)
        w.setframerate(sr)
        w.writeframes(pcm.tobytes())
    decoded = pcm.astype(np.float64) / 32768.0
    return decoded[:, 0] if data.ndim == 1 else decoded


def read_wav(path) -> tuple[np.ndarray, int]:
    """(samples float64 in -1..1, frames x channels; sample rate) of a 16-bit PCM WAV."""
    with wave.open(str(path), "rb") as w:
        if w.getsampwidth() != 2:
            raise ValueError(f"{path}: {8 * w.getsampwidth()}-bit samples; 16-bit PCM expected")
        pcm = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2").reshape(-1, w.getnchannels())
        return pcm.astype(np.float64) / 32768.0, w.getframerate()
