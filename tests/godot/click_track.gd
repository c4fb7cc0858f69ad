extends RefCounted
## Music for the Godot tests and benchmarks: clicks (20 ms noise bursts) on every beat over a faint
## noise floor, as a 16-bit AudioStreamWAV, mono at 44.1 kHz unless asked otherwise.

const RATE := 44100


## `amplitude`: the clicks' peak scale; `stereo`: the same clicks in both channels.
static func make(
	bpm: float, seconds: float, seed := 7, amplitude := 0.6, rate := RATE, stereo := false
) -> AudioStreamWAV:
	var count := int(seconds * rate)
	var period := int(60.0 / bpm * rate)
	var burst := int(0.02 * rate)
	var decay := 0.004 * rate
	var channels := 2 if stereo else 1
	var rng := RandomNumberGenerator.new()
	rng.seed = seed
	var data := PackedByteArray()
	data.resize(count * 2 * channels)
	for i in count:
		var since := i % period
		var value := 0.001 * rng.randfn()
		if since < burst:
			value += amplitude * exp(-since / decay) * rng.randfn()
		var sample := clampi(int(value * 32767.0), -32768, 32767)
		for c in channels:
			data.encode_s16((i * channels + c) * 2, sample)
	var wav := AudioStreamWAV.new()
	wav.format = AudioStreamWAV.FORMAT_16_BITS
	wav.mix_rate = rate
	wav.stereo = stereo
	wav.data = data
	return wav
