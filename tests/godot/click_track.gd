extends RefCounted
## Music for the Godot tests and benchmarks: clicks (20 ms noise bursts) on every beat over a faint
## noise floor, as a 16-bit mono AudioStreamWAV at 44.1 kHz.

const RATE := 44100


static func make(bpm: float, seconds: float, seed := 7) -> AudioStreamWAV:
	var count := int(seconds * RATE)
	var period := int(60.0 / bpm * RATE)
	var rng := RandomNumberGenerator.new()
	rng.seed = seed
	var data := PackedByteArray()
	data.resize(count * 2)
	for i in count:
		var since := i % period
		var value := 0.001 * rng.randfn()
		if since < 882:
			value += 0.6 * exp(-since / 176.4) * rng.randfn()
		data.encode_s16(i * 2, clampi(int(value * 32767.0), -32768, 32767))
	var wav := AudioStreamWAV.new()
	wav.format = AudioStreamWAV.FORMAT_16_BITS
	wav.mix_rate = RATE
	wav.data = data
	return wav
