#include "core/midi/symbolic_analyzer.h"

#include "core/midi/smf_reader.h"

#include <algorithm>
#include <cmath>

namespace cadenza::midi {

using features::Channel;
using features::Frame;

namespace {

constexpr double full_scale_sine_rms = 0.70710678118654752;
constexpr double attack_seconds = 0.05, release_seconds = 0.5; // the schema's Envelope

// A phase as a float in [0, 1): a double just under 1 would round up to 1.0f.
float unit_phase(double phase) {
	return std::clamp(static_cast<float>(phase), 0.0f, std::nextafter(1.0f, 0.0f));
}

// Settings outside what makes sense are brought inside, so no setting can divide by zero.
SymbolicConfig checked(SymbolicConfig config) {
	config.frame_rate = std::clamp(config.frame_rate, 1, 1000);
	config.note_decay_db_per_second = std::max(0.0, config.note_decay_db_per_second);
	config.chord_seconds = std::max(0.0, config.chord_seconds);
	config.density_window_seconds = std::max(0.1, config.density_window_seconds);
	config.accent_window_seconds = std::max(0.0, config.accent_window_seconds);
	config.stuck_note_seconds = std::max(1.0, config.stuck_note_seconds);
	IoiTempoConfig &tempo = config.tempo;
	tempo.min_bpm = std::clamp(tempo.min_bpm, 10.0, 600.0);
	tempo.max_bpm = std::clamp(tempo.max_bpm, tempo.min_bpm, 600.0);
	tempo.window_seconds = std::max(1.0, tempo.window_seconds);
	tempo.timing_sigma = std::clamp(tempo.timing_sigma, 0.005, 0.5);
	tempo.recency_seconds = std::max(0.5, tempo.recency_seconds);
	tempo.prior_centre_bpm = std::clamp(tempo.prior_centre_bpm, tempo.min_bpm, tempo.max_bpm);
	tempo.prior_octaves = std::max(0.1, tempo.prior_octaves);
	return config;
}

} // namespace

// The clock's sample rate is the frame rate: a symbolic source has no audio samples.
SymbolicAnalyzer::SymbolicAnalyzer(const SymbolicConfig &config) :
		config_(checked(config)), clock_(config_.frame_rate, config_.frame_rate), beat_tracker_(config_.tempo) {}

features::ChannelSet SymbolicAnalyzer::provided_channels() {
	features::ChannelSet set;
	for (Channel channel : {Channel::Pitch, Channel::PitchConfidence, Channel::PitchChange, Channel::Voiced,
				 Channel::Beat, Channel::BeatPhase, Channel::Tempo, Channel::TempoConfidence, Channel::BeatAccent,
				 Channel::Rms, Channel::Loudness, Channel::Envelope, Channel::OnsetStrength, Channel::Onset,
				 Channel::NoteDensity}) {
		set.set(static_cast<size_t>(features::index(channel)));
	}
	return set;
}

void SymbolicAnalyzer::use_tempo_map(const TempoMap &map) {
	tempo_map_ = map;
}

bool SymbolicAnalyzer::push(const Event &event) {
	Event sane = event;
	if (!std::isfinite(sane.time)) {
		sane.time = clock_.time(std::max<int64_t>(next_frame_ - 1, 0));
	}
	return queue_.push(sane);
}

void SymbolicAnalyzer::apply(const Event &event) {
	Event sane = event;
	sane.time = std::isfinite(event.time) ? std::max(event.time, last_event_time_) : last_event_time_;
	last_event_time_ = sane.time;
	notes_.apply(sane);
	if (sane.type == EventType::NoteOn) {
		const float strength = static_cast<float>(sane.value) / 127.0f;
		frame_onset_ = true;
		frame_onset_strength_ = std::max(frame_onset_strength_, strength);
		note_onset(sane.time, strength);
	}
}

void SymbolicAnalyzer::note_onset(double time, float strength) {
	if (has_beat_ && std::fabs(time - latest_beat_) <= config_.accent_window_seconds) {
		beat_accent_ = std::max(beat_accent_, strength);
	}
	if (onset_count_ > 0) {
		Onset &latest = onsets_[(onset_start_ + onset_count_ - 1) % onset_history];
		if (time - latest.time <= config_.chord_seconds) {
			latest.strength = std::max(latest.strength, strength);
			beat_tracker_.chord_tone(strength);
			return;
		}
	}
	if (onset_count_ == onset_history) {
		onset_start_ = (onset_start_ + 1) % onset_history;
		--onset_count_;
	}
	onsets_[(onset_start_ + onset_count_) % onset_history] = {time, strength};
	++onset_count_;
	beat_tracker_.add_onset(time, strength);
}

float SymbolicAnalyzer::accent_near(double beat_time) const {
	float accent = 0.0f;
	for (size_t i = onset_count_; i-- > 0;) {
		const Onset &onset = onsets_[(onset_start_ + i) % onset_history];
		if (onset.time < beat_time - config_.accent_window_seconds) {
			break;
		}
		if (onset.time <= beat_time + config_.accent_window_seconds) {
			accent = std::max(accent, onset.strength);
		}
	}
	return accent;
}

Frame SymbolicAnalyzer::next_frame() {
	const int64_t k = next_frame_++;
	const double time = clock_.time(k);
	for (const Event *event = queue_.front(); event && event->time < time; event = queue_.front()) {
		apply(*event);
		queue_.pop();
	}
	notes_.release_started_before(time - config_.stuck_note_seconds);

	Frame frame;
	frame.index = k;
	frame.time = time;

	const int melody = notes_.melody_note(config_.pitch_channels);
	if (melody >= 0) {
		frame[Channel::PitchChange] = last_melody_note_ >= 0 ? static_cast<float>(melody - last_melody_note_) : 0.0f;
		last_melody_note_ = melody;
		frame[Channel::PitchConfidence] = frame[Channel::Voiced] = 1.0f;
	}
	frame[Channel::Pitch] = static_cast<float>(std::max(last_melody_note_, 0));

	// Level: each sounding note's amplitude (v/127)^2, decayed in dB since its onset; powers add.
	double power = 0.0;
	const double decay = config_.note_decay_db_per_second;
	notes_.for_each_sounding([&](int, int, int velocity, double onset) {
		const double v = velocity / 127.0;
		const double decayed_db = decay * std::max(0.0, time - onset);
		power += v * v * v * v * std::pow(10.0, -decayed_db / 10.0);
	});
	const double rms = full_scale_sine_rms * std::sqrt(power);
	const double step = 1.0 / config_.frame_rate;
	const double seconds = rms > envelope_ ? attack_seconds : release_seconds;
	envelope_ += (rms - envelope_) * (1.0 - std::exp(-step / seconds));
	frame[Channel::Rms] = static_cast<float>(rms);
	frame[Channel::Loudness] = static_cast<float>(rms > 1e-5 ? std::max(-100.0, 20.0 * std::log10(rms)) : -100.0);
	frame[Channel::Envelope] = static_cast<float>(envelope_);

	frame[Channel::Onset] = frame_onset_ ? 1.0f : 0.0f;
	frame[Channel::OnsetStrength] = frame_onset_strength_;
	frame_onset_ = false;
	frame_onset_strength_ = 0.0f;

	int recent = 0;
	for (size_t i = onset_count_; i-- > 0;) {
		if (onsets_[(onset_start_ + i) % onset_history].time < time - config_.density_window_seconds) {
			break;
		}
		++recent;
	}
	frame[Channel::NoteDensity] = static_cast<float>(recent / config_.density_window_seconds);

	if (tempo_map_ && !config_.beats_from_onsets) {
		tempo_map_beats(frame, time);
	} else {
		onset_beats(frame, time);
	}
	frame[Channel::BeatAccent] = beat_accent_;
	return frame;
}

void SymbolicAnalyzer::tempo_map_beats(Frame &frame, double time) {
	// The frame is nearest to the beats in [its time - half a frame, its time + half a frame). The
	// boundaries are computed the same way for both neighbours, so every beat lands on one frame.
	const int64_t k = next_frame_ - 1;
	const double rate = 2.0 * config_.frame_rate;
	const double before = static_cast<double>(2 * k - 1) / rate, after = static_cast<double>(2 * k + 1) / rate;
	const double last_beat = std::ceil(tempo_map_->beats_at_seconds(after)) - 1.0;
	if (last_beat >= std::ceil(tempo_map_->beats_at_seconds(before))) {
		frame[Channel::Beat] = 1.0f;
		has_beat_ = true;
		latest_beat_ = tempo_map_->seconds_at_beat(last_beat);
		beat_accent_ = accent_near(latest_beat_);
	}
	const double beat_start = tempo_map_->seconds_at_beat(last_beat);
	const double beat_end = tempo_map_->seconds_at_beat(last_beat + 1.0);
	const double phase = beat_end > beat_start ? (time - beat_start) / (beat_end - beat_start) : 0.0;
	frame[Channel::BeatPhase] = unit_phase(phase);
	frame[Channel::Tempo] = static_cast<float>(tempo_map_->beats_per_minute_at(time));
	frame[Channel::TempoConfidence] = 1.0f;
}

void SymbolicAnalyzer::onset_beats(Frame &frame, double time) {
	if (beat_tracker_.advance(time, 0.5 / config_.frame_rate)) {
		frame[Channel::Beat] = 1.0f;
		has_beat_ = true;
		latest_beat_ = beat_tracker_.latest_beat();
		beat_accent_ = accent_near(latest_beat_);
	}
	frame[Channel::BeatPhase] = unit_phase(beat_tracker_.phase(time));
	frame[Channel::Tempo] = static_cast<float>(beat_tracker_.bpm());
	frame[Channel::TempoConfidence] = static_cast<float>(beat_tracker_.confidence());
}

// GCC 16 at -O3 takes the optional<TempoMap> assignment in use_tempo_map(), inlined here, as reading
// the fresh analyser's disengaged map (-Wmaybe-uninitialized, a false positive -Werror makes fatal).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
std::vector<Frame> analyze_events(
		std::span<const Event> events, int64_t frame_count, const SymbolicConfig &config, const TempoMap *tempo_map) {
	SymbolicAnalyzer analyzer(config);
	if (tempo_map) {
		analyzer.use_tempo_map(*tempo_map);
	}
	std::vector<Frame> frames;
	frames.reserve(static_cast<size_t>(std::max<int64_t>(frame_count, 0)));
	size_t next = 0;
	for (int64_t k = 0; k < frame_count; ++k) {
		// Not "time < frame time": a time that is not a number must not hold back the rest.
		while (next < events.size() && !(events[next].time >= analyzer.next_frame_time())) {
			analyzer.apply(events[next++]);
		}
		frames.push_back(analyzer.next_frame());
	}
	return frames;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

std::vector<Frame> analyze_file(const MidiFile &file, const SymbolicConfig &config, double tail_seconds) {
	const double seconds = file.duration + std::max(0.0, tail_seconds);
	const int rate = std::clamp(config.frame_rate, 1, 1000);
	const auto frame_count = static_cast<int64_t>(std::floor(seconds * rate)) + 1;
	return analyze_events(file.events, frame_count, config, &file.tempo_map);
}

} // namespace cadenza::midi
