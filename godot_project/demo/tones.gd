extends RefCounted
## Sounds the demo makes itself: a plucked, piano-like tone for a MIDI note, and a short piece of
## such tones for when the default recording is missing. 16-bit mono AudioStreamWAVs.

const RATE := 44100
# Harmonics of the tone and their levels: a soft, slightly bright timbre.
const HARMONICS := [1.0, 0.5, 0.25, 0.12, 0.06]
# The fallback piece: (MIDI note, beats) pairs, a broken-chord phrase in C major at BEAT_SECONDS.
const PHRASE := [
	[60, 1],
	[64, 1],
	[67, 1],
	[72, 1],
	[71, 1],
	[67, 1],
	[64, 2],
	[62, 1],
	[65, 1],
	[69, 1],
	[74, 1],
	[72, 1],
	[69, 1],
	[65, 2],
	[64, 1],
	[67, 1],
	[72, 1],
	[76, 1],
	[74, 1],
	[71, 1],
	[67, 1],
	[62, 1],
	[60, 4],
]
const BEAT_SECONDS := 0.5


## One note of `seconds`, decaying like a struck string, peak `level` (0..1).
static func note(pitch: int, seconds := 1.5, level := 0.5) -> AudioStreamWAV:
	var samples := PackedFloat32Array()
	samples.resize(int(seconds * RATE))
	_add_note(samples, 0, pitch, seconds, level)
	return _wav(samples)


## The fallback piece, repeated until it lasts at least `seconds`.
static func piece(seconds: float) -> AudioStreamWAV:
	var phrase_beats := 0
	for step in PHRASE:
		phrase_beats += step[1]
	var repeats := maxi(1, ceili(seconds / (phrase_beats * BEAT_SECONDS)))
	var samples := PackedFloat32Array()
	samples.resize(int((repeats * phrase_beats + 2) * BEAT_SECONDS * RATE))
	var beat := 0
	for r in repeats:
		for step in PHRASE:
			var start := int(beat * BEAT_SECONDS * RATE)
			# The first beat of every bar a little louder, so there is a metre to find.
			var level := 0.45 if beat % 4 == 0 else 0.3
			_add_note(samples, start, step[0], (step[1] + 1) * BEAT_SECONDS, level)
			beat += step[1]
	return _wav(samples)


static func _add_note(
	samples: PackedFloat32Array, start: int, pitch: int, seconds: float, level: float
) -> void:
	var frequency := 440.0 * pow(2.0, (pitch - 69) / 12.0)
	var count := mini(int(seconds * RATE), samples.size() - start)
	for i in count:
		var t := float(i) / RATE
		# A 5 ms attack (no click), then an exponential decay.
		var envelope := minf(1.0, t / 0.005) * exp(-3.0 * t)
		var value := 0.0
		for h in HARMONICS.size():
			value += HARMONICS[h] * sin(TAU * frequency * (h + 1) * t)
		samples[start + i] += level * envelope * value / 2.0


static func _wav(samples: PackedFloat32Array) -> AudioStreamWAV:
	var data := PackedByteArray()
	data.resize(samples.size() * 2)
	for i in samples.size():
		data.encode_s16(i * 2, clampi(int(samples[i] * 32767.0), -32768, 32767))
	var wav := AudioStreamWAV.new()
	wav.format = AudioStreamWAV.FORMAT_16_BITS
	wav.mix_rate = RATE
	wav.data = data
	return wav
