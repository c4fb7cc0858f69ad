extends RefCounted
## Sounds the demo makes itself: a plucked, piano-like tone for a MIDI note, and a short looping
## phrase of such tones for when the default recording is missing. 16-bit mono AudioStreamWAVs, at
## a rate that keeps making them quick in GDScript.

const RATE := 22050
const NOTE_SECONDS := 1.5  # by then a tone has decayed to 1 %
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


## One note, decaying like a struck string.
static func note(pitch: int) -> AudioStreamWAV:
	return _wav(_tone(pitch))


## The fallback piece: one phrase, looping.
static func piece() -> AudioStreamWAV:
	var beats := 0
	for step in PHRASE:
		beats += step[1]
	var samples := PackedFloat32Array()
	samples.resize(int(beats * BEAT_SECONDS * RATE))
	var tones := {}
	var beat := 0
	for step in PHRASE:
		if not tones.has(step[0]):
			tones[step[0]] = _tone(step[0])
		var tone: PackedFloat32Array = tones[step[0]]
		var start := int(beat * BEAT_SECONDS * RATE)
		# The first beat of every bar louder, so there is a metre to find. A note rings on into
		# the next ones, and past the end into the loop's start.
		var level := 1.0 if beat % 4 == 0 else 0.6
		for i in tone.size():
			samples[(start + i) % samples.size()] += level * tone[i]
		beat += step[1]
	var wav := _wav(samples)
	wav.loop_mode = AudioStreamWAV.LOOP_FORWARD
	wav.loop_end = samples.size()
	return wav


static func _tone(pitch: int) -> PackedFloat32Array:
	var frequency := 440.0 * pow(2.0, (pitch - 69) / 12.0)
	var samples := PackedFloat32Array()
	samples.resize(int(NOTE_SECONDS * RATE))
	for i in samples.size():
		var t := float(i) / RATE
		# A 5 ms attack (no click), then an exponential decay.
		var envelope := minf(1.0, t / 0.005) * exp(-3.0 * t)
		var value := 0.0
		for h in HARMONICS.size():
			value += HARMONICS[h] * sin(TAU * frequency * (h + 1) * t)
		samples[i] = 0.25 * envelope * value
	return samples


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
