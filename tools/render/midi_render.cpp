#include "render/midi_render.h"

#include "core/midi/smf_reader.h"

#include <fluidsynth.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

namespace cadenza::midi {

namespace {

struct SettingsDeleter {
	void operator()(fluid_settings_t *settings) const { delete_fluid_settings(settings); }
};
struct SynthDeleter {
	void operator()(fluid_synth_t *synth) const { delete_fluid_synth(synth); }
};

void send(fluid_synth_t *synth, const Event &event) {
	const int channel = event.channel & 15;
	switch (event.type) {
		case EventType::NoteOn:
			fluid_synth_noteon(synth, channel, event.number, event.value);
			break;
		case EventType::NoteOff:
			fluid_synth_noteoff(synth, channel, event.number);
			break;
		case EventType::PolyPressure:
			fluid_synth_key_pressure(synth, channel, event.number, event.value);
			break;
		case EventType::ControlChange:
			fluid_synth_cc(synth, channel, event.number, event.value);
			break;
		case EventType::ProgramChange:
			fluid_synth_program_change(synth, channel, event.number);
			break;
		case EventType::ChannelPressure:
			fluid_synth_channel_pressure(synth, channel, event.value);
			break;
		case EventType::PitchBend:
			fluid_synth_pitch_bend(synth, channel, std::clamp(event.bend + 8192, 0, 16383));
			break;
	}
}

// The options' channels, soundfont and length; why not, or "" with `seconds` (the music and its tail) set.
std::string check_options(double duration, const RenderOptions &options, double *seconds) {
	if (options.channels != 1 && options.channels != 2) {
		return "render_midi: channels must be 1 or 2, not " + std::to_string(options.channels);
	}
	std::error_code error;
	if (!std::filesystem::is_regular_file(options.soundfont, error)) {
		return "render_midi: soundfont not found: " + options.soundfont +
			   (options.soundfont == default_soundfont ? " (Debian package fluid-soundfont-gm)" : "");
	}
	*seconds = std::max(0.0, duration) + std::max(0.0, options.tail_seconds);
	if (!(*seconds <= options.max_seconds)) {
		return "render_midi: " + std::to_string(*seconds) + " s is longer than max_seconds (" +
			   std::to_string(options.max_seconds) + ")";
	}
	return "";
}

using Settings = std::unique_ptr<fluid_settings_t, SettingsDeleter>;
using Synth = std::unique_ptr<fluid_synth_t, SynthDeleter>;

// FluidSynth's settings for the options; null (with why in `error`) if it cannot make them or the rate.
Settings make_settings(const RenderOptions &options, std::string *error) {
	// Creating settings probes FluidSynth's audio drivers, which warns about ones it cannot use (SDL3
	// without SDL_Init); no driver is used here, so those warnings are held back.
	const fluid_log_function_t warn = fluid_set_log_function(FLUID_WARN, nullptr, nullptr);
	Settings settings(new_fluid_settings());
	fluid_set_log_function(FLUID_WARN, warn, nullptr);
	if (!settings) {
		*error = "render_midi: FluidSynth could not create its settings";
		return nullptr;
	}
	double lowest = 0, highest = 0;
	fluid_settings_getnum_range(settings.get(), "synth.sample-rate", &lowest, &highest);
	if (options.sample_rate < lowest || options.sample_rate > highest) {
		*error = "render_midi: FluidSynth renders at " + std::to_string(static_cast<int>(lowest)) + " to " +
				 std::to_string(static_cast<int>(highest)) + " Hz, not " + std::to_string(options.sample_rate);
		return nullptr;
	}
	fluid_settings_setnum(settings.get(), "synth.sample-rate", options.sample_rate);
	fluid_settings_setnum(settings.get(), "synth.gain", options.gain);
	fluid_settings_setint(settings.get(), "synth.reverb.active", options.effects);
	fluid_settings_setint(settings.get(), "synth.chorus.active", options.effects);
	fluid_settings_setint(settings.get(), "synth.threadsafe-api", 0); // one thread drives it
	// Loads only the samples the music uses: the GM soundfont is 140 MB.
	fluid_settings_setint(settings.get(), "synth.dynamic-sample-loading", 1);
	return settings;
}

// A synthesizer with the options' soundfont loaded; null (with why in `error`) if either fails.
Synth make_synth(fluid_settings_t *settings, const RenderOptions &options, std::string *error) {
	Synth synth(new_fluid_synth(settings));
	if (!synth) {
		*error = "render_midi: FluidSynth could not create a synthesizer";
		return nullptr;
	}
	if (fluid_synth_sfload(synth.get(), options.soundfont.c_str(), 1) == FLUID_FAILED) {
		*error = "render_midi: FluidSynth could not load the soundfont " + options.soundfont;
		return nullptr;
	}
	return synth;
}

// Plays the events into `result`'s samples, each at its time (clamped into the render), for `seconds`.
void render_events(fluid_synth_t *synth, std::span<const Event> events, double seconds, const RenderOptions &options,
		RenderResult *result) {
	const auto total = static_cast<int64_t>(std::ceil(seconds * options.sample_rate));
	result->sample_rate = options.sample_rate;
	result->channels = options.channels;
	result->samples.resize(static_cast<size_t>(total) * static_cast<size_t>(options.channels));
	constexpr int block = 4096;
	std::vector<float> left(block), right(block);
	int64_t rendered = 0;
	auto render_to = [&](int64_t end) {
		while (rendered < end) {
			const int count = static_cast<int>(std::min<int64_t>(block, end - rendered));
			fluid_synth_write_float(synth, count, left.data(), 0, 1, right.data(), 0, 1);
			float *out = result->samples.data() + rendered * options.channels;
			for (int i = 0; i < count; ++i) {
				if (options.channels == 1) {
					out[i] = 0.5f * (left[static_cast<size_t>(i)] + right[static_cast<size_t>(i)]);
				} else {
					out[2 * i] = left[static_cast<size_t>(i)];
					out[2 * i + 1] = right[static_cast<size_t>(i)];
				}
			}
			rendered += count;
			if (options.progress) {
				options.progress(static_cast<double>(rendered) / static_cast<double>(total));
			}
		}
	};
	for (const Event &event : events) {
		const double time = std::isfinite(event.time) ? event.time : 0.0;
		render_to(std::clamp<int64_t>(
				std::llround(std::clamp(time, 0.0, seconds) * options.sample_rate), rendered, total));
		send(synth, event);
	}
	render_to(total);
}

// Scales the samples so their largest magnitude is `target` (silence stays silence).
void normalize(std::vector<float> &samples, double target) {
	float peak = 0.0f;
	for (const float sample : samples) {
		peak = std::max(peak, std::abs(sample));
	}
	if (peak > 0.0f) {
		const auto scale = static_cast<float>(target) / peak;
		for (float &sample : samples) {
			sample *= scale;
		}
	}
}

} // namespace

RenderResult render_midi(std::span<const Event> events, double duration, const RenderOptions &options) {
	RenderResult result;
	double seconds = 0;
	if (result.error = check_options(duration, options, &seconds); !result.error.empty()) {
		return result;
	}
	const Settings settings = make_settings(options, &result.error);
	if (!settings) {
		return result;
	}
	const Synth synth = make_synth(settings.get(), options, &result.error);
	if (!synth) {
		return result;
	}
	render_events(synth.get(), events, seconds, options, &result);
	if (options.normalize_peak > 0.0) {
		normalize(result.samples, options.normalize_peak);
	}
	return result;
}

RenderOptions playback_options() {
	RenderOptions options;
	options.sample_rate = 44100;
	options.channels = 1;
	options.normalize_peak = 0.7079; // -3 dBFS
	return options;
}

std::vector<int16_t> to_pcm16(std::span<const float> samples, int64_t *clipped) {
	std::vector<int16_t> pcm(samples.size());
	int64_t outside = 0;
	for (size_t i = 0; i < samples.size(); ++i) {
		const float sample = samples[i];
		const float kept = std::isfinite(sample) ? std::clamp(sample, -1.0f, 1.0f) : 0.0f;
		outside += kept != sample;
		pcm[i] = static_cast<int16_t>(std::lrint(kept * 32767.0f));
	}
	if (clipped) {
		*clipped = outside;
	}
	return pcm;
}

RenderResult render_midi(const MidiFile &file, const RenderOptions &options) {
	return render_midi(file.events, file.duration, options);
}

} // namespace cadenza::midi
