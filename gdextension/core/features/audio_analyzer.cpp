#include "core/features/audio_analyzer.h"

#include "core/features/aubio_log.h"

#include <aubio/aubio.h>

#include <algorithm>
#include <cmath>

namespace cadenza::features {

namespace {

constexpr int mel_bands = 40;
constexpr float max_amplitude = 16.0f; // samples beyond +-16 full scale count as +-16
constexpr float mfcc_max_hz = 8000.0f;
constexpr float voiced_confidence = 0.8f; // YIN confidence above which a pitch is trusted
constexpr float voiced_rms = 0.003f;	  // about -50 dBFS: quieter than this is not a note
constexpr double envelope_attack_s = 0.05, envelope_release_s = 0.5;
constexpr double note_density_window_s = 2.0;
constexpr float beat_gate_rms = 0.001f;		// -60 dBFS: beats in a quieter envelope are not music
constexpr float onset_peak_decay = 0.9995f; // per hop: the accent scale forgets in ~20 s

// The analysis hop: the power of two nearest to 11.6 ms (512 samples at 44.1 kHz), so every
// sample rate gets the time resolution aubio's trackers are tuned for.
uint_t hop_for(int64_t sample_rate) {
	const double ideal = static_cast<double>(sample_rate) / 86.1328;
	return static_cast<uint_t>(std::exp2(std::round(std::log2(ideal))));
}

// aubio's trackers can answer NaN or infinity on pathological input (a lone spike, long silence
// after a blast); such an answer carries no information, so it reads as `fallback`.
float finite_or(float x, float fallback) {
	return std::isfinite(x) ? x : fallback;
}

} // namespace

// The aubio objects and buffers, all made at creation.
struct AudioAnalyzer::Aubio {
	uint_t hop, window;
	fvec_t *hop_buffer, *ring, *frame_window, *hann;
	uint_t ring_pos = 0;
	aubio_fft_t *fft;
	fvec_t *complex_spectrum;
	cvec_t *spectrum;
	aubio_mfcc_t *mfcc;
	fvec_t *mfcc_out;
	aubio_specdesc_t *centroid, *flux;
	fvec_t *descriptor;
	aubio_tempo_t *tempo;
	aubio_onset_t *onset;
	aubio_pitch_t *pitch;
	fvec_t *tracker_out;

	Aubio(int64_t sample_rate) {
		const auto sr = static_cast<uint_t>(sample_rate);
		hop = hop_for(sample_rate);
		window = 2 * hop;
		hop_buffer = new_fvec(hop);
		ring = new_fvec(window);
		frame_window = new_fvec(window);
		hann = new_aubio_window(const_cast<char_t *>("hanningz"), window);
		fft = new_aubio_fft(window);
		complex_spectrum = new_fvec(window);
		spectrum = new_cvec(window);
		mfcc = new_aubio_mfcc(window, mel_bands, mfcc_count, sr);
		// Bands fixed in Hz, so input at any rate from 16 kHz up gives comparable coefficients.
		aubio_mfcc_set_mel_coeffs(mfcc, 0.0f, std::min(mfcc_max_hz, 0.5f * static_cast<float>(sample_rate) - 1.0f));
		mfcc_out = new_fvec(mfcc_count);
		centroid = new_aubio_specdesc(const_cast<char_t *>("centroid"), window);
		flux = new_aubio_specdesc(const_cast<char_t *>("specflux"), window);
		descriptor = new_fvec(1);
		tempo = new_aubio_tempo("default", window, hop, sr);
		// aubio tests for silence on the hop after a beat, so a click track over digital silence
		// loses most beats; Cadenza gates beats on its own envelope instead (beat_gate_rms).
		aubio_tempo_set_silence(tempo, -1000.0f);
		onset = new_aubio_onset("default", window, hop, sr);
		// YIN through the FFT: yinfft in aubio 0.4.9 reports no confidence, and yinfast does.
		// Four hops (46 ms at 44.1 kHz) hold two periods of anything above 43 Hz: cello and left hand.
		pitch = new_aubio_pitch("yinfast", 4 * hop, hop, sr);
		aubio_pitch_set_unit(pitch, "midi");
		tracker_out = new_fvec(1);
	}

	~Aubio() {
		del_fvec(tracker_out);
		del_aubio_pitch(pitch);
		del_aubio_onset(onset);
		del_aubio_tempo(tempo);
		del_fvec(descriptor);
		del_aubio_specdesc(flux);
		del_aubio_specdesc(centroid);
		del_fvec(mfcc_out);
		del_aubio_mfcc(mfcc);
		del_cvec(spectrum);
		del_fvec(complex_spectrum);
		del_aubio_fft(fft);
		del_fvec(hann);
		del_fvec(frame_window);
		del_fvec(ring);
		del_fvec(hop_buffer);
	}

	bool complete() const {
		return hop_buffer && ring && frame_window && hann && fft && complex_spectrum && spectrum && mfcc && mfcc_out &&
			   centroid && flux && descriptor && tempo && onset && pitch && tracker_out;
	}
};

std::unique_ptr<AudioAnalyzer::Aubio> AudioAnalyzer::make_aubio(int64_t sample_rate, std::string *error) {
	if (sample_rate < 8000 || sample_rate > 192000) {
		*error = "sample rate " + std::to_string(sample_rate) + " Hz is outside 8000..192000 Hz";
		return nullptr;
	}
	route_aubio_log();
	auto aubio = std::make_unique<Aubio>(sample_rate);
	if (!aubio->complete()) {
		*error = "aubio could not create its analysers for " + std::to_string(sample_rate) + " Hz";
		return nullptr;
	}
	return aubio;
}

std::unique_ptr<AudioAnalyzer> AudioAnalyzer::create(const AudioAnalyzerSettings &settings, std::string *error) {
	if (settings.frame_rate < 1 || settings.frame_rate > 1000) {
		*error = "frame rate " + std::to_string(settings.frame_rate) + " is outside 1..1000 frames/s";
		return nullptr;
	}
	std::unique_ptr<Aubio> aubio = make_aubio(settings.sample_rate, error);
	if (!aubio) {
		return nullptr;
	}
	return std::unique_ptr<AudioAnalyzer>(new AudioAnalyzer(settings, std::move(aubio)));
}

AudioAnalyzer::AudioAnalyzer(const AudioAnalyzerSettings &settings, std::unique_ptr<Aubio> aubio) :
		settings_(settings), clock_(settings.sample_rate, settings.frame_rate), aubio_(std::move(aubio)) {
	std::fill(std::begin(onset_samples_), std::end(onset_samples_), -1);
}

bool AudioAnalyzer::prepare_sample_rate(int64_t sample_rate, std::string *error) {
	prepared_ = make_aubio(sample_rate, error);
	prepared_rate_ = sample_rate;
	return prepared_ != nullptr;
}

void AudioAnalyzer::switch_sample_rate() {
	aubio_ = std::move(prepared_);
	settings_.sample_rate = prepared_rate_;
	clock_ = FrameClock(prepared_rate_, settings_.frame_rate);
	// The next frame comes one frame period into the new audio.
	origin_frame_ = next_frame_ - 1;
	samples_ = 0;
	hop_fill_ = 0;
	last_beat_sample_ = -1;
	beat_clock_.reset();
	beat_since_frame_ = onset_since_frame_ = false;
	onset_strength_since_frame_ = 0.0f;
	std::fill(std::begin(onset_samples_), std::end(onset_samples_), -1);
	// What the old stream's trackers said does not describe the new audio.
	pitch_ = pitch_confidence_ = beat_accent_ = 0.0f;
}

AudioAnalyzer::~AudioAnalyzer() = default;

ChannelSet AudioAnalyzer::provided_channels() const {
	ChannelSet all;
	return all.set();
}

double AudioAnalyzer::window_seconds() const {
	return static_cast<double>(aubio_->window) / static_cast<double>(settings_.sample_rate);
}

int64_t AudioAnalyzer::consume(const float *interleaved, int64_t count, int channels) {
	// A frame whose audio is all in comes first: it must not see the samples after its instant.
	if (frame_due()) {
		compute_frame();
		return 0;
	}
	Aubio &a = *aubio_;
	const int64_t to_frame = frame_end(next_frame_) - samples_;
	const int64_t to_hop = a.hop - hop_fill_;
	const int64_t n = std::min({count, to_frame, to_hop});
	const float scale = 1.0f / static_cast<float>(channels);
	for (int64_t i = 0; i < n; ++i) {
		float sum = 0.0f;
		for (int c = 0; c < channels; ++c) {
			const float x = interleaved[i * channels + c];
			if (std::isfinite(x)) {
				// Far past clipping is not music; bounding it keeps every spectrum finite.
				sum += std::clamp(x, -max_amplitude, max_amplitude);
			} else {
				++sanitized_samples_;
			}
		}
		const float mono = sum * scale;
		a.hop_buffer->data[hop_fill_++] = mono;
		a.ring->data[a.ring_pos] = mono;
		a.ring_pos = (a.ring_pos + 1) % a.window;
	}
	samples_ += n;
	if (hop_fill_ == static_cast<int>(a.hop)) {
		analyse_hop();
		hop_fill_ = 0;
	}
	return n;
}

void AudioAnalyzer::analyse_hop() {
	Aubio &a = *aubio_;
	aubio_onset_do(a.onset, a.hop_buffer, a.tracker_out);
	const bool onset = a.tracker_out->data[0] != 0.0f;
	const float strength = std::max(0.0f, finite_or(aubio_onset_get_descriptor(a.onset), 0.0f));
	onset_strength_peak_ = std::max(strength, onset_strength_peak_ * onset_peak_decay);
	onset_strength_since_frame_ = std::max(onset_strength_since_frame_, strength);
	if (onset) {
		onset_since_frame_ = true;
		onset_samples_[onset_next_] = static_cast<int64_t>(aubio_onset_get_last(a.onset));
		onset_next_ = (onset_next_ + 1) % onset_history;
	}

	aubio_tempo_do(a.tempo, a.hop_buffer, a.tracker_out);
	if (a.tracker_out->data[0] != 0.0f) {
		beat_since_frame_ = true;
		last_beat_sample_ = static_cast<int64_t>(aubio_tempo_get_last(a.tempo));
		beat_accent_ = std::clamp(onset_strength_since_frame_ / onset_strength_peak_, 0.0f, 1.0f);
	}

	aubio_pitch_do(a.pitch, a.hop_buffer, a.tracker_out);
	pitch_ = finite_or(a.tracker_out->data[0], 0.0f);
	pitch_confidence_ = std::clamp(finite_or(aubio_pitch_get_confidence(a.pitch), 0.0f), 0.0f, 1.0f);
}

void AudioAnalyzer::compute_frame() {
	Aubio &a = *aubio_;
	Frame &f = history_[computed_ % pending_capacity];
	f = Frame{};
	f.index = next_frame_;
	f.time = clock_.time(next_frame_);
	const double sr = static_cast<double>(settings_.sample_rate);
	const double fps = static_cast<double>(settings_.frame_rate);

	// The window ending at this frame's instant, oldest sample first.
	double energy = 0.0;
	for (uint_t i = 0; i < a.window; ++i) {
		const float x = a.ring->data[(a.ring_pos + i) % a.window];
		a.frame_window->data[i] = x * a.hann->data[i];
		energy += static_cast<double>(x) * x;
	}
	// Magnitudes only: aubio_fft_do would also compute every bin's phase, which nothing here reads.
	aubio_fft_do_complex(a.fft, a.frame_window, a.complex_spectrum);
	const uint_t bins = a.window / 2 + 1;
	const smpl_t *c = a.complex_spectrum->data;
	a.spectrum->norm[0] = std::fabs(c[0]);
	for (uint_t k = 1; k < bins - 1; ++k) {
		a.spectrum->norm[k] = std::sqrt(c[k] * c[k] + c[a.window - k] * c[a.window - k]);
	}
	a.spectrum->norm[bins - 1] = std::fabs(c[a.window / 2]);
	aubio_mfcc_do(a.mfcc, a.spectrum, a.mfcc_out);
	for (int i = 0; i < mfcc_count; ++i) {
		f[mfcc(i)] = finite_or(a.mfcc_out->data[i], 0.0f);
	}
	aubio_specdesc_do(a.centroid, a.spectrum, a.descriptor);
	f[Channel::SpectralCentroid] = finite_or(static_cast<float>(a.descriptor->data[0] * sr / a.window), 0.0f);
	aubio_specdesc_do(a.flux, a.spectrum, a.descriptor);
	f[Channel::SpectralFlux] = finite_or(a.descriptor->data[0], 0.0f);

	const auto rms = static_cast<float>(std::sqrt(energy / a.window));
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

	const int64_t now = frame_end(next_frame_);
	const float bpm = std::max(0.0f, finite_or(aubio_tempo_get_bpm(a.tempo), 0.0f));
	// aubio places beats on its hop grid and re-phases them every 1.5 s, so they jitter and drift by
	// 10-30 ms against the music; the frames report the steady grid fitted to them (beat_clock.h).
	const bool heard = beat_since_frame_ && envelope_ >= beat_gate_rms && last_beat_sample_ >= 0;
	const double beats_before = beat_clock_.beats();
	beat_clock_.update(1.0 / static_cast<double>(settings_.frame_rate), bpm,
			heard ? std::optional<double>(static_cast<double>(now - last_beat_sample_) / static_cast<double>(sr))
				  : std::nullopt);
	const bool on_grid = beat_clock_.rate() > 0.0 && std::floor(beat_clock_.beats()) > std::floor(beats_before);
	f[Channel::Beat] = on_grid && envelope_ >= beat_gate_rms ? 1.0f : 0.0f;
	f[Channel::Tempo] = bpm;
	f[Channel::TempoConfidence] = std::clamp(finite_or(aubio_tempo_get_confidence(a.tempo), 0.0f), 0.0f, 1.0f);
	f[Channel::BeatAccent] = beat_accent_;
	if (beat_clock_.rate() > 0.0) {
		f[Channel::BeatPhase] = static_cast<float>(beat_clock_.phase());
	}

	f[Channel::Onset] = onset_since_frame_ ? 1.0f : 0.0f;
	f[Channel::OnsetStrength] = std::clamp(onset_strength_since_frame_ / onset_strength_peak_, 0.0f, 1.0f);
	int recent = 0;
	const auto window = static_cast<int64_t>(note_density_window_s * sr);
	for (const int64_t onset : onset_samples_) {
		recent += onset >= 0 && onset > now - window && onset <= now;
	}
	f[Channel::NoteDensity] = static_cast<float>(recent / note_density_window_s);

	beat_since_frame_ = onset_since_frame_ = false;
	onset_strength_since_frame_ = 0.0f;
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
