#include "core/features/audio_analyzer.h"

#include "core/features/aubio_log.h"
#include "core/features/aubio_values.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace cadenza::features {

namespace {

constexpr int input_block = AudioAnalyzer::offline_block; // input samples taken at a time, at most
constexpr float voiced_confidence = 0.8f;				  // YIN confidence above which a pitch is trusted
constexpr float voiced_rms = 1e-4f;						  // -80 dBFS: quieter than this is not a note
constexpr double envelope_attack_s = 0.05, envelope_release_s = 0.5;
constexpr double note_density_window_s = 2.0;
// -85 dBFS: beats in a quieter envelope are not music. Low enough that a quiet input (a -50 dBFS
// render turned down 25 dB) keeps its beats; a steady noise floor above it has no beats to find.
constexpr float beat_gate_rms = 5.6e-5f;

// The analysis rate in whole Hz, as aubio's objects take it.
int whole_hz(double rate) {
	return static_cast<int>(std::lround(rate));
}

} // namespace

std::unique_ptr<AudioAnalyzer> AudioAnalyzer::create(const AudioAnalyzerSettings &settings, std::string *error) {
	if (settings.frame_rate < 1 || settings.frame_rate > 1000) {
		*error = "frame rate " + std::to_string(settings.frame_rate) + " is outside 1..1000 frames/s";
		return nullptr;
	}
	if (settings.sample_rate < 8000 || settings.sample_rate > 192000) {
		*error = "sample rate " + std::to_string(settings.sample_rate) + " Hz is outside 8000..192000 Hz";
		return nullptr;
	}
	route_aubio_log();
	std::unique_ptr<AudioAnalyzer> analyzer(new AudioAnalyzer(settings));
	if (!analyzer->valid()) {
		*error = "aubio could not create its analysers for " + std::to_string(settings.sample_rate) + " Hz";
		return nullptr;
	}
	return analyzer;
}

AudioAnalyzer::AudioAnalyzer(const AudioAnalyzerSettings &settings) :
		settings_(settings),
		clock_(settings.sample_rate, settings.frame_rate),
		input_(settings.sample_rate, input_block),
		window_(input_.rate()),
		pitch_tracker_(window_.hop(), whole_hz(input_.rate())),
		hop_shape_(window_.bins()),
		onsets_(window_.hop(), whole_hz(input_.rate())),
		tempo_(window_.hop(), whole_hz(input_.rate())),
		mfcc_(window_.window(), whole_hz(input_.rate())),
		frame_shape_(window_.bins()),
		block_(input_block, 0.0f) {}

bool AudioAnalyzer::valid() const {
	return window_.valid() && pitch_tracker_.valid() && onsets_.valid() && tempo_.valid() && mfcc_.valid();
}

ChannelSet AudioAnalyzer::provided_channels() const {
	ChannelSet all;
	return all.set();
}

int64_t AudioAnalyzer::consume(const float *interleaved, int64_t count, int channels) {
	// A frame whose audio is all in comes first: it must not see the samples after its instant.
	if (frame_due()) {
		compute_frame(frame_spectrum());
		return 0;
	}
	// Up to the frame's instant or the input sample that completes the hop, whichever comes first.
	const int64_t to_hop =
			static_cast<int64_t>(window_.hop() - window_.hop_fill()) * (int64_t{1} << input_.halvings()) -
			input_.pending();
	const int64_t n = std::min({count, frame_end(next_frame_) - samples_, to_hop, int64_t{input_block}});
	float *analysed = block_.data();
	window_.add(analysed, input_.process(interleaved, n, channels, analysed));
	samples_ += n;
	if (window_.hop_complete()) {
		analyse_hop(pitch_tracker_.push(window_.hop_samples()), hop_spectrum());
		window_.next_hop();
	}
	return n;
}

AudioAnalyzer::HopSpectrum AudioAnalyzer::hop_spectrum() {
	HopSpectrum spectrum;
	hop_shape_.hfc_and_flux(window_.magnitudes(), spectrum.hfc, spectrum.flux);
	return spectrum;
}

AudioAnalyzer::FrameSpectrum AudioAnalyzer::frame_spectrum() {
	FrameSpectrum spectrum;
	const float *magnitudes = window_.magnitudes();
	mfcc_.compute(magnitudes, spectrum.cepstrum);
	frame_shape_.centroid_and_flux(magnitudes, spectrum.centroid_bin, spectrum.flux);
	spectrum.energy = window_.energy();
	return spectrum;
}

void AudioAnalyzer::analyse_hop(PitchYinFast::Pitch pitch, const HopSpectrum &spectrum) {
	onsets_.step(spectrum.hfc, window_.hop_samples());
	if (tempo_.step(spectrum.flux, window_.hop_samples())) {
		beat_accent_ = onsets_.accent_at(tempo_.last_beat_sample(), input_.rate());
	}
	pitch_ = finite_or(pitch.midi, 0.0f);
	pitch_confidence_ = std::clamp(finite_or(pitch.confidence, 0.0f), 0.0f, 1.0f);
}

void AudioAnalyzer::compute_frame(const FrameSpectrum &spectrum) {
	Frame &f = history_[computed_ % pending_capacity];
	f = Frame{};
	f.index = next_frame_;
	f.time = clock_.time(next_frame_);
	const double sr = input_.rate();
	const double fps = static_cast<double>(settings_.frame_rate);

	// The window ending at this frame's instant.
	for (int i = 0; i < mfcc_count; ++i) {
		f[mfcc(i)] = finite_or(spectrum.cepstrum[i], 0.0f);
	}
	f[Channel::SpectralCentroid] = finite_or(static_cast<float>(spectrum.centroid_bin * sr / window_.window()), 0.0f);
	f[Channel::SpectralFlux] = finite_or(spectrum.flux, 0.0f);

	const auto rms = static_cast<float>(std::sqrt(spectrum.energy / window_.window()));
	f[Channel::Rms] = rms;
	f[Channel::Loudness] = std::max(-100.0f, 20.0f * std::log10(std::max(rms, 1e-5f)));
	const double tau = rms > envelope_ ? envelope_attack_s : envelope_release_s;
	const auto keep = static_cast<float>(std::exp(-1.0 / (tau * fps)));
	envelope_ = keep * envelope_ + (1.0f - keep) * rms;
	f[Channel::Envelope] = envelope_;

	const bool voiced = pitch_confidence_ >= voiced_confidence && rms >= voiced_rms && pitch_ > 0.0f;
	if (voiced) {
		f[Channel::PitchChange] = held_pitch_ > 0.0f ? pitch_ - held_pitch_ : 0.0f;
		held_pitch_ = pitch_;
	}
	f[Channel::Pitch] = held_pitch_;
	f[Channel::PitchConfidence] = pitch_confidence_;
	f[Channel::Voiced] = voiced ? 1.0f : 0.0f;

	const int64_t now = window_.analysed();
	const float bpm = tempo_.bpm();
	// aubio places beats on its hop grid and re-phases them every 1.5 s, so they jitter and drift by
	// 10-30 ms against the music; the frames report the steady grid fitted to them (beat_clock.h).
	const int64_t last_beat = tempo_.last_beat_sample();
	const bool heard = tempo_.beat_since_frame() && envelope_ >= beat_gate_rms && last_beat >= 0;
	const double beats_before = beat_clock_.beats();
	beat_clock_.update(
			1.0 / fps, bpm, heard ? std::optional<double>(static_cast<double>(now - last_beat) / sr) : std::nullopt);
	const bool on_grid = beat_clock_.rate() > 0.0 && std::floor(beat_clock_.beats()) > std::floor(beats_before);
	f[Channel::Beat] = on_grid && envelope_ >= beat_gate_rms ? 1.0f : 0.0f;
	f[Channel::Tempo] = bpm;
	f[Channel::TempoConfidence] = tempo_.confidence();
	f[Channel::BeatAccent] = beat_accent_;
	if (beat_clock_.rate() > 0.0) {
		f[Channel::BeatPhase] = static_cast<float>(beat_clock_.phase());
	}

	f[Channel::Onset] = onsets_.onset_since_frame() ? 1.0f : 0.0f;
	f[Channel::OnsetStrength] = onsets_.strength_since_frame();
	const auto window = static_cast<int64_t>(note_density_window_s * sr);
	f[Channel::NoteDensity] = static_cast<float>(onsets_.onsets_within(now, window) / note_density_window_s);

	tempo_.take_frame();
	onsets_.take_frame();
	++next_frame_;
	++computed_;
}

const Frame *AudioAnalyzer::pop_frame() {
	const int64_t ready = flushing_ ? computed_ : computed_ - lookahead_frames();
	if (emitted_ >= ready) {
		return nullptr;
	}
	const int64_t j = emitted_++;
	out_ = history_[j % pending_capacity];
	finish_frame(out_);
	return &out_;
}

// Fills the MFCC deltas of `frame`: the least-squares slope over five frames, centred on it or, in
// causal mode, on the frame two before it. Frames before the start or after the end repeat the
// first or last one.
void AudioAnalyzer::finish_frame(Frame &frame) {
	const int64_t centre = settings_.delta == DeltaMode::Centred ? frame.index : frame.index - 2;
	auto coefficient = [&](int64_t k, int i) {
		k = std::clamp<int64_t>(k, 0, computed_ - 1);
		return history_[k % pending_capacity][mfcc(i)];
	};
	for (int i = 0; i < mfcc_count; ++i) {
		frame[mfcc_delta(i)] = (coefficient(centre + 1, i) - coefficient(centre - 1, i) +
									   2.0f * (coefficient(centre + 2, i) - coefficient(centre - 2, i))) /
							   10.0f;
	}
}

} // namespace cadenza::features
